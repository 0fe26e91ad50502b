// A user's program on the installed gazecast::client: it watches a world's compact stream,
// decodes it, and plays each character's frames back at a display's 120 Hz (R35), printing
// what it rendered.
//   consumer HOST:PORT WORLD TOKEN SECONDS
#include <gazecast/client/client.hpp>
#include <gazecast/client/compact_decoder.hpp>
#include <gazecast/client/frame_player.hpp>

#include <chrono>
#include <cstdio>
#include <set>
#include <string>

namespace gc = gazecast::client;
namespace pb = gazecast::v1;

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: consumer HOST:PORT WORLD TOKEN SECONDS\n");
    return 2;
  }
  gc::Client client(argv[1]);
  client.useWorld(argv[2], argv[3]);
  const double seconds = std::stod(argv[4]);

  pb::WatchRequest request;
  request.set_world_id(argv[2]);
  request.set_encoding(pb::FRAME_ENCODING_COMPACT);
  auto context = client.context(std::chrono::seconds(static_cast<long>(seconds) + 10));
  auto reader = client.stub().Watch(context.get(), request);

  const auto start = std::chrono::steady_clock::now();
  const auto now_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  gc::CompactDecoder decoder;
  gc::FramePlayer player;
  std::set<std::string> characters;
  pb::WatchResponse message;
  int ticks = 0, samples = 0;
  double next_display_s = 0.0, last_render_s = -1e9;
  pb::CharacterFrame shown;
  while (now_s() < seconds && reader->Read(&message)) {
    ++ticks;
    for (const auto& f : decoder.apply(message).frames) {
      player.push(f, message.tick().t_s(), now_s());
      characters.insert(f.character_id());
    }
    // The display frames that passed while this tick was on its way.
    for (; next_display_s <= now_s(); next_display_s += 1.0 / 120.0) {
      for (const auto& id : characters) {
        if (!player.sampleInto(id, next_display_s, shown)) continue;
        ++samples;
        if (player.renderTimeS() < last_render_s) {
          std::fprintf(stderr, "consumer: render time went back\n");
          return 1;
        }
        last_render_s = player.renderTimeS();
      }
    }
  }
  context->TryCancel();
  reader->Finish();
  std::printf(
      "consumer: %d ticks, %zu characters, %d samples, delay %.3f s, last: %s head yaw "
      "%.1f deg at server time %.3f s\n",
      ticks, characters.size(), samples, player.delayS(), shown.character_id().c_str(),
      shown.head().yaw_deg(), player.renderTimeS());
  return ticks > 0 && samples > 0 ? 0 : 1;
}
