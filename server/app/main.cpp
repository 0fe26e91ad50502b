// gazecast-server: serves gazecast.v1 until SIGTERM or SIGINT, then shuts down gracefully
// (every open request CANCELLED, every stream a status, within --shutdown-deadline-ms).

#include "app.hpp"
#include "log.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <filesystem>
#include <iostream>

int main(int argc, char** argv) {
  using gazecast::service::ServerOptions;
  ServerOptions options;
  std::string profiles_dir, world_id = "columns", world_scene, world_token;
  bool no_world = false, stepped = false;
  int shutdown_deadline_ms = 2000;

  CLI::App cli{"gazecast-server: the attention model of Gillies & Dodgson over gRPC"};
  // A flag given twice takes its last value, so flags typed after an image's defaults
  // (`podman run gazecast-server --listen ...`) override them.
  cli.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  // Every flag can also come from a config file (TOML or INI: `listen = "0.0.0.0:50051"`).
  cli.set_config("--config", "", "config file of flag values, by their long names");
  cli.add_option("--listen", options.listen, "HOST:PORT to serve on (port 0: any free port)")
      ->capture_default_str();
  cli.add_option("--metrics-listen", options.metrics_listen,
                 "HOST:PORT serving Prometheus text at /metrics");
  cli.add_option("--threads", options.threads,
                 "threads running the worlds; each world's tick spreads its characters over "
                 "as many (the same output for any number)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  cli.add_option("--tls-cert", options.tls_cert_file, "PEM certificate (with --tls-key: TLS)");
  cli.add_option("--tls-key", options.tls_key_file, "PEM private key");
  cli.add_option("--admin-token", options.service.admin_token, "token that CreateWorld requires");
  cli.add_option("--max-worlds", options.service.max_worlds, "limit on worlds")
      ->check(CLI::PositiveNumber);
  cli.add_option("--max-characters", options.service.host.max_characters, "limit per world")
      ->check(CLI::PositiveNumber);
  cli.add_option("--max-objects", options.service.host.max_objects, "limit per world")
      ->check(CLI::PositiveNumber);
  cli.add_option("--max-watchers", options.service.host.max_watchers, "limit per world")
      ->check(CLI::PositiveNumber);
  cli.add_option("--max-event-backlog", options.service.watch.max_backlog,
                 "events a watcher may be behind by before --watch-stall-s applies")
      ->check(CLI::Range(std::size_t{1}, std::size_t{10000000}))
      ->capture_default_str();
  cli.add_option("--watch-stall-s", options.service.watch.stall_s,
                 "seconds a watcher that far behind may take no message (stopped reading)")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  cli.add_option("--max-requests-per-s", options.service.host.max_requests_per_s,
                 "calls per second on one world (0: no limit)")
      ->check(CLI::Range(0.0, 1e9));
  cli.add_option("--checkpoint-dir", options.service.checkpoints.dir,
                 "write every world here and restore them at start (SIGTERM keeps them live)");
  cli.add_option("--checkpoint-interval-s", options.service.checkpoints.interval_s,
                 "seconds between checkpoints of a world")
      ->check(CLI::Range(0.01, 3600.0))
      ->capture_default_str();
  cli.add_option("--max-message-bytes", options.max_message_bytes,
                 "largest message accepted or sent")
      ->check(CLI::Range(std::size_t{1024}, std::size_t{1} << 30));
  cli.add_option("--profiles-dir", profiles_dir,
                 "directory of profile JSON files, loaded as presets");
  std::string actions_dir;
  cli.add_option("--actions-dir", actions_dir,
                 "directory of action template JSON files (R33), defined in every world");
  cli.add_option("--world-id", world_id, "id of the start-up world")->capture_default_str();
  cli.add_option("--world-scene", world_scene,
                 "scene file of the start-up world (default: the columns scene)");
  cli.add_option("--world-token", world_token,
                 "fixed access token of the start-up world (default: random)");
  cli.add_flag("--world-stepped", stepped, "make the start-up world STEPPED");
  cli.add_flag("--no-world", no_world, "create no start-up world");
  cli.add_option("--shutdown-deadline-ms", shutdown_deadline_ms, "grace period at shutdown")
      ->check(CLI::Range(0, 600000));
  std::string log_level = "info";
  cli.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();
  CLI11_PARSE(cli, argc, argv);
  if (!gazecast::service::log::configure(log_level)) {
    std::cerr << "gazecast-server: --log-level '" << log_level << "' is unknown\n";
    return 2;
  }

  if (!profiles_dir.empty()) {
    if (auto e = gazecast::app::loadPresets(profiles_dir, options.service.presets)) {
      std::cerr << "gazecast-server: " << *e << "\n";
      return 2;
    }
  }

  if (!actions_dir.empty()) {
    auto loaded = gazecast::loadActionsDir(actions_dir);
    if (auto* e = std::get_if<std::string>(&loaded)) {
      std::cerr << "gazecast-server: " << *e << "\n";
      return 2;
    }
    options.service.actions = std::get<std::vector<gazecast::ActionTemplate>>(std::move(loaded));
  }

  // Signals are taken by sigwait below, so block them before any thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  // The checkpoint directory's worlds, then the start-up world, before the port opens.
  std::string created_token;
  const auto prepare =
      [&](gazecast::service::GazecastService& service) -> std::optional<std::string> {
    if (!options.service.checkpoints.dir.empty()) {
      std::error_code error;
      std::filesystem::create_directories(options.service.checkpoints.dir, error);
      if (error) {
        return "--checkpoint-dir '" + options.service.checkpoints.dir + "': " + error.message();
      }
    }
    // A refused checkpoint file is logged, not fatal.
    for (const std::string& line : service.registry().restoreAll()) {
      gazecast::service::log::info("checkpoint", {{"result", line}});
    }
    if (no_world || service.registry().find(world_id)) return std::nullopt;
    auto scene = world_scene.empty() ? gazecast::parseScene(gazecast::app::defaultSceneJson(),
                                                            "columns.json (embedded)")
                                     : [&]() -> std::variant<gazecast::Scene, std::string> {
      auto loaded = gazecast::loadSceneFile(world_scene);
      if (auto* e = std::get_if<gazecast::SceneFileError>(&loaded)) return e->message;
      return std::get<gazecast::Scene>(std::move(loaded));
    }();
    if (auto* e = std::get_if<std::string>(&scene)) return *e;
    auto created = gazecast::app::createWorldFromScene(service, std::get<gazecast::Scene>(scene),
                                                       world_id, stepped, world_token);
    if (const auto* refused = std::get_if<grpc::Status>(&created)) {
      return "start-up world: " + refused->error_message();
    }
    created_token = std::get<std::string>(created);
    return std::nullopt;
  };
  gazecast::service::Server server(options);
  if (auto e = server.start(prepare)) {
    std::cerr << "gazecast-server: " << *e << "\n";
    return 2;
  }
  if (!created_token.empty()) {
    std::cout << "{\"event\":\"world_created\",\"world_id\":\"" << world_id
              << "\",\"access_token\":\"" << created_token << "\"}" << std::endl;
  }
  std::cout << "{\"event\":\"listening\",\"address\":\"" << options.listen
            << "\",\"port\":" << server.port() << "}" << std::endl;

  int signal_number = 0;
  sigwait(&signals, &signal_number);
  std::cout << "{\"event\":\"shutting_down\",\"signal\":" << signal_number << "}" << std::endl;
  server.shutdown(std::chrono::milliseconds(shutdown_deadline_ms));
  std::cout << "{\"event\":\"stopped\"}" << std::endl;
  return 0;
}
