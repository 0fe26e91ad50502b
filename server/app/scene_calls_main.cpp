// gazecast-scene-calls: prints a scene as the gRPC calls that replay it through a STEPPED
// world (scene_calls.hpp), one JSON line each, for clients in any language:
//   gazecast-scene-calls SCENE.json [--world ID] [--seed N] [--duration S] [--tick-hz H]

#include "scene_calls.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App cli{"gazecast-scene-calls: a scene as the gRPC calls that replay it"};
  // A flag given twice takes its last value, so flags typed after an image's defaults
  // (`podman run gazecast-server --listen ...`) override them.
  cli.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  std::string scene_path, world_id = "recording";
  gazecast::RunOptions options;
  cli.add_option("scene", scene_path, "scene file (scenes/README.md)")->required();
  cli.add_option("--world", world_id, "id of the world the calls create")->capture_default_str();
  cli.add_option("--seed", options.seed, "world seed (overrides the scene's)");
  cli.add_option("--duration", options.duration_s, "seconds to run (overrides the scene's)");
  cli.add_option("--tick-hz", options.tick_hz, "ticks per second (overrides the scene's)");
  CLI11_PARSE(cli, argc, argv);

  auto loaded = gazecast::loadSceneFile(scene_path);
  if (const auto* error = std::get_if<gazecast::SceneFileError>(&loaded)) {
    std::cerr << "gazecast-scene-calls: " << error->message << '\n';
    return 1;
  }
  const auto& scene = std::get<gazecast::Scene>(loaded);
  auto settings = gazecast::resolveRunSettings(scene, options);
  if (const auto* error = std::get_if<std::string>(&settings)) {
    std::cerr << "gazecast-scene-calls: " << *error << '\n';
    return 2;
  }
  for (const auto& call :
       gazecast::app::sceneCalls(scene, std::get<gazecast::RunSettings>(settings), world_id)) {
    std::cout << gazecast::app::callJson(call) << '\n';
  }
  return 0;
}
