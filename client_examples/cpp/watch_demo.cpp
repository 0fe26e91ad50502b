// watch_demo: a small gazecast client. It adds a second character to a world (by default
// the server's start-up "columns" world), then watches both for a few seconds and prints
// where each one looks, a few lines a second. With --talk-with, the added character starts
// a conversation with that one (R29), speaking, and the last column says whom each looks
// at and whether they hold eye contact (R28). With --compact it watches compact frames
// (FRAME_ENCODING_COMPACT, decoded with gazecast/client/compact_decoder.hpp) and says how many
// bytes a character-frame took; with --near and --radius, only the characters around one.
//
//   watch_demo --server 127.0.0.1:50051 --world columns --token TOKEN --seconds 5
//              [--talk-with walker] [--compact] [--near walker --radius 3]

#include <gazecast/client/client.hpp>
#include <gazecast/client/compact_decoder.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

namespace pb = gazecast::v1;
using gazecast::client::focusName;
using gazecast::client::sourceName;

int main(int argc, char** argv) {
  std::string server = "127.0.0.1:50051", world = "columns", token, visitor = "visitor", talk_with;
  double seconds = 5.0, rate_hz = 4.0, radius_m = 0.0;
  bool compact = false;
  std::string near;
  CLI::App cli{"watch_demo: print a few seconds of live gaze from a gazecast server"};
  cli.add_option("--server", server, "HOST:PORT of gazecast-server")->capture_default_str();
  cli.add_option("--world", world, "world to watch")->capture_default_str();
  cli.add_option("--token", token, "the world's access token")->required();
  cli.add_option("--add-character", visitor, "id of a character to add first (\"\": none)")
      ->capture_default_str();
  cli.add_option("--talk-with", talk_with, "a character the added one talks to (R29)");
  cli.add_option("--seconds", seconds, "how long to watch")->check(CLI::Range(0.1, 3600.0));
  cli.add_option("--rate-hz", rate_hz, "messages per second")->check(CLI::Range(0.1, 1000.0));
  cli.add_flag("--compact", compact, "watch compact frames");
  cli.add_option("--near", near, "only the characters around this one (with --radius)");
  cli.add_option("--radius", radius_m, "the area's radius in metres")->check(CLI::Range(0.01, 1e6));
  CLI11_PARSE(cli, argc, argv);

  gazecast::client::Client client(server);
  client.useWorld(world, token);

  if (!visitor.empty()) {
    pb::AddCharacterRequest add;
    add.set_world_id(world);
    add.set_character_id(visitor);
    add.set_preset("looks-ahead");
    add.mutable_body()->mutable_position_m()->set_x(0.6);
    add.mutable_body()->mutable_velocity_m_s()->set_z(1.0);
    pb::AddCharacterResponse added;
    const grpc::Status status =
        client.stub().AddCharacter(client.context(std::chrono::seconds(5)).get(), add, &added);
    if (!status.ok() && status.error_code() != grpc::StatusCode::ALREADY_EXISTS) {
      std::cerr << "watch_demo: AddCharacter: " << status.error_message() << "\n";
      return 1;
    }
  }

  if (!visitor.empty() && !talk_with.empty()) {
    pb::StartConversationRequest talk;
    talk.set_world_id(world);
    talk.set_conversation_id(visitor + "-chat");
    talk.add_members(visitor);
    talk.add_members(talk_with);
    talk.set_speaker(visitor);
    pb::StartConversationResponse started;
    const grpc::Status status = client.stub().StartConversation(
        client.context(std::chrono::seconds(5)).get(), talk, &started);
    if (!status.ok() && status.error_code() != grpc::StatusCode::ALREADY_EXISTS) {
      std::cerr << "watch_demo: StartConversation: " << status.error_message() << "\n";
      return 1;
    }
  }

  pb::WatchRequest request;
  request.set_world_id(world);
  request.set_rate_hz(rate_hz);
  if (compact) request.set_encoding(pb::FRAME_ENCODING_COMPACT);
  if (!near.empty()) {
    request.mutable_area()->set_character_id(near);
    request.mutable_area()->set_radius_m(radius_m > 0.0 ? radius_m : 5.0);
  }
  gazecast::client::CompactDecoder decoder;
  std::size_t wire_bytes = 0, frame_count = 0;
  auto context = client.context(std::chrono::seconds(static_cast<long>(seconds) + 5));
  auto reader = client.stub().Watch(context.get(), request);
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  pb::WatchResponse message;
  std::printf("%8s  %-13s %-14s %-10s %-6s %8s %8s %9s %5s  %s\n", "t (s)", "character", "looks at",
              "source", "look", "head yaw", "eyes yaw", "shoulders", "lids", "social");
  while (std::chrono::steady_clock::now() < until && reader->Read(&message)) {
    const std::vector<pb::CharacterFrame> frames =
        compact ? decoder.apply(message).frames
                : std::vector<pb::CharacterFrame>(message.tick().frames().begin(),
                                                  message.tick().frames().end());
    wire_bytes += message.ByteSizeLong();
    frame_count += frames.size();
    for (const auto& f : frames) {
      // R20: the lids' closure (0 open, 1 shut); "-" for a character without lids.
      char lids[8] = "-";
      if (f.has_lids()) {
        std::snprintf(lids, sizeof lids, "%.2f",
                      std::max(f.left_lid_closure(), f.right_lid_closure()));
      }
      // R28: whom it looks at, and eye contact.
      std::string social = f.looking_at().empty() ? "-" : "at " + f.looking_at();
      if (!f.eye_contact().empty()) social += ", eye contact";
      std::printf("%8.2f  %-13s %-14s %-10s %-6s %8.1f %8.1f %9.1f %5s  %s\n", message.tick().t_s(),
                  f.character_id().c_str(), focusName(f.focus()).c_str(),
                  sourceName(f.source()).c_str(),
                  f.look() == pb::LOOK_CLASS_GLANCE ? "glance" : "gaze", f.head().yaw_deg(),
                  0.5 * (f.left_eye().yaw_deg() + f.right_eye().yaw_deg()), f.shoulder_yaw_deg(),
                  lids, social.c_str());
    }
  }
  std::printf(
      "%zu frames, %.1f bytes per character-frame on the wire (%s)\n", frame_count,
      static_cast<double>(wire_bytes) / static_cast<double>(std::max<std::size_t>(1, frame_count)),
      compact ? "compact" : "full");
  context->TryCancel();
  const grpc::Status status = reader->Finish();
  if (!status.ok() && status.error_code() != grpc::StatusCode::CANCELLED) {
    std::cerr << "watch_demo: Watch: " << status.error_message() << "\n";
    return 1;
  }
  return 0;
}
