#include "app.hpp"

#include "convert.hpp"
#include "runner.hpp"

#include <google/protobuf/util/json_util.h>

#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>

namespace gazecast::app {

std::optional<std::string> loadPresets(const std::string& directory,
                                       std::map<std::string, Profile>& presets) {
  auto listed = jsonFilesIn(directory, "profiles");
  if (auto* error = std::get_if<std::string>(&listed)) return *error;
  for (const auto& path : std::get<std::vector<std::filesystem::path>>(listed)) {
    std::ifstream in(path);
    std::ostringstream text;
    text << in.rdbuf();
    v1::Profile message;
    const auto status = google::protobuf::util::JsonStringToMessage(text.str(), &message);
    if (!status.ok()) return path.string() + ": " + std::string(status.message());
    Profile profile;
    if (auto problem = applyParameters(profile, convert::setParameters(message))) {
      return path.string() + ": " + *problem;
    }
    presets[path.stem().string()] = profile;
  }
  return std::nullopt;
}

std::variant<std::string, grpc::Status> createWorldFromScene(service::GazecastService& service,
                                                             const Scene& scene,
                                                             const std::string& world_id,
                                                             bool stepped,
                                                             const std::string& token) {
  v1::CreateWorldRequest request;
  request.set_world_id(world_id);
  request.set_seed(scene.world.seed);
  request.set_tick_hz(scene.world.tick_hz);
  request.set_clock(stepped ? v1::CLOCK_MODE_STEPPED : v1::CLOCK_MODE_REALTIME);
  auto created = service.createWorld(request, token);
  if (auto* refused = std::get_if<grpc::Status>(&created)) return *refused;
  const auto& [access_token, world] = std::get<0>(created);
  std::promise<std::optional<std::string>> done;
  world.host->post(
      [&done, &scene, host = world.host] { done.set_value(populateWorld(host->world(), scene)); });
  if (auto e = done.get_future().get()) return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, *e);
  return access_token;
}

}  // namespace gazecast::app
