// The scene parser, and the world a scene builds: any bytes parse to a Scene or to an
// error naming the place; a parsed scene's setup and script commands apply (or are
// refused) and the world steps, without a crash or a sanitizer report.

#include "runner.hpp"
#include "scene.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto parsed = gazecast::parseScene(text, "fuzz.json");
  auto* scene = std::get_if<gazecast::Scene>(&parsed);
  if (scene == nullptr) {
    if (std::get<std::string>(parsed).rfind("fuzz.json", 0) != 0) __builtin_trap();  // no place
    return 0;
  }
  gazecast::World world(scene->world);
  if (gazecast::populateWorld(world, *scene)) return 0;
  // The script all at once (its timing is the script player's, tested elsewhere).
  for (const gazecast::ScriptStep& step : scene->script) (void)world.apply(step.command);
  for (int tick = 0; tick < 3; ++tick) world.step();
  (void)world.end(gazecast::Reason::kShutdown);
  return 0;
}
