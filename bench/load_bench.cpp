// load_bench: the service under load, measured from real clients over loopback.
//
// Creates a REALTIME world of N characters in an in-process gazecast server, attaches W
// watchers (all characters, every tick) and, for D seconds, reports delivered character
// frames per second, skipped ticks, and the latency from an Immediate call to the first
// Watch message that shows it (its STARTED event). In the same run it measures the raw
// limit: plain gRPC server streams of messages of the same size, one write in flight, over
// as many connections as the watchers use (at most 10).
// Prints one JSON object per configuration.
//
// Worlds: "grid", characters standing 2 m apart among 200 objects; "columns", the columns
// crowd: the paper's walk (Figures 5-6) for a crowd, lanes of "looks-around" walkers at
// 1.2 m/s between rows of columns. --encoding compact watches with FRAME_ENCODING_COMPACT;
// --verify adds a full watcher beside the first and compares the decoded compact frames
// with its frames at the ticks both received.
//
//   load_bench [--characters 1000] [--watchers 1,10,100] [--seconds 5] [--world grid|columns]
//              [--encoding full|compact] [--verify]

#include <gazecast/client/compact_decoder.hpp>
#include "gazecast_bench/raw.grpc.pb.h"
#include "load_clients.hpp"
#include "load_worlds.hpp"
#include "server.hpp"

#include <grpcpp/grpcpp.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <sys/resource.h>

namespace {

namespace pb = gazecast::v1;
using Clock = std::chrono::steady_clock;
using load_bench::authorized;
using load_bench::connections;
using load_bench::kMaxConnections;
using load_bench::RawReader;
using load_bench::RawService;
using load_bench::Watcher;

// This process's resident memory, in MiB.
double residentMb() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  long size = 0, resident = 0;
  if (f != nullptr) {
    if (std::fscanf(f, "%ld %ld", &size, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(resident) * 4096.0 / (1024.0 * 1024.0);
}

// This process's CPU time so far (user and system, every thread), in seconds: the server's
// and the clients' together, as the raw limit's are.
double cpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  int characters = 1000;
  std::vector<int> watcher_counts{1, 10, 100};
  double seconds = 5.0;
  std::string world_kind = "grid", encoding_name = "full";
  bool verify = false;
  std::uint32_t nearest = 0, check_nearest = 50;
  double rate_hz = 0.0, budget = 0.0, warm_up_s = 0.0;
  bool omit_awareness = false, probe_apart = false;
  CLI::App cli{"load_bench: gazecast Watch throughput and Immediate-to-frame latency"};
  cli.add_option("--characters", characters)->check(CLI::Range(1, 100000));
  cli.add_option("--watchers", watcher_counts)->delimiter(',');
  cli.add_option("--seconds", seconds)->check(CLI::Range(0.5, 600.0));
  cli.add_option("--world", world_kind)->check(CLI::IsMember({"grid", "columns"}));
  cli.add_option("--encoding", encoding_name)->check(CLI::IsMember({"full", "compact"}));
  cli.add_flag("--verify", verify, "compare decoded compact frames with a full watcher's");
  cli.add_option("--nearest", nearest,
                 "each watcher an area: its N nearest characters around a character's place");
  cli.add_option("--check-nearest", check_nearest,
                 "how many of the first watcher's nearest must be in each of its messages");
  cli.add_option("--rate-hz", rate_hz, "each watcher's rate (0: every tick)")
      ->check(CLI::Range(0.0, 1000.0));
  cli.add_option("--budget", budget, "each watcher's max_bytes_per_s (0: none)");
  cli.add_flag("--omit-awareness", omit_awareness, "watch frames and events only");
  cli.add_flag("--probe-apart", probe_apart,
               "the probe watches on a connection of its own, not its Immediates' (an experiment: "
               "its stream's flow control then cannot hold up the calls' replies)");
  cli.add_option("--warm-up", warm_up_s,
                 "seconds the world runs before the watchers join (past its first sweeps)")
      ->check(CLI::Range(0.0, 60.0));
  CLI11_PARSE(cli, argc, argv);
  const pb::FrameEncoding encoding =
      encoding_name == "compact" ? pb::FRAME_ENCODING_COMPACT : pb::FRAME_ENCODING_FULL;

  gazecast::service::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.service.host.max_watchers = 100000;
  options.service.host.max_characters = 1000000;
  options.service.host.max_requests_per_s = 0;
  gazecast::service::Server server(options);
  if (auto e = server.start()) {
    std::fprintf(stderr, "load_bench: %s\n", e->c_str());
    return 1;
  }
  const std::string target = "127.0.0.1:" + std::to_string(server.port());
  auto channel = grpc::CreateChannel(target, grpc::InsecureChannelCredentials());
  auto stub = pb::Gazecast::NewStub(channel);

  // Raw limit server on its own port.
  RawService raw_service;
  int raw_port = 0;
  grpc::ServerBuilder raw_builder;
  raw_builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &raw_port);
  raw_builder.RegisterService(&raw_service);
  auto raw_server = raw_builder.BuildAndStart();

  for (const int watchers : watcher_counts) {
    const std::string world = "load-" + std::to_string(watchers);
    pb::CreateWorldRequest create;
    create.set_world_id(world);
    create.set_seed(1);
    pb::CreateWorldResponse created;
    grpc::ClientContext create_context;
    if (!stub->CreateWorld(&create_context, create, &created).ok()) return 1;
    const std::string token = created.access_token();
    pb::PushSnapshotRequest snapshot;
    snapshot.set_world_id(world);
    std::vector<pb::AddCharacterRequest> adds;
    (world_kind == "columns" ? load_bench::columnsWorld : load_bench::gridWorld)(world, characters,
                                                                                 snapshot, adds);
    pb::PushSnapshotResponse pushed;
    if (!stub->PushSnapshot(authorized(token).get(), snapshot, &pushed).ok()) return 1;
    for (const auto& add : adds) {
      pb::AddCharacterResponse added;
      if (!stub->AddCharacter(authorized(token).get(), add, &added).ok()) return 1;
    }

    std::this_thread::sleep_for(std::chrono::duration<double>(warm_up_s));
    // Latency probe: its own watcher, watching the requester "probe".
    std::mutex probe_mutex;
    std::map<std::string, Clock::time_point> sent;
    std::vector<double> latencies_ms;
    std::vector<std::unique_ptr<Watcher>> all;
    const auto watch_channels = connections(target, std::min(watchers, kMaxConnections));
    // --nearest: watcher w's area is centred near character w * 7919's place (off the grid's
    // nodes, so no two characters are at the same distance from it).
    const auto centreOf = [&](int w) {
      const auto& p = adds[static_cast<std::size_t>(w) * 7919 % adds.size()].body().position_m();
      pb::Vec3 c;
      c.set_x(p.x() + 0.37);
      c.set_z(p.z() + 0.61);
      return c;
    };
    for (int w = 0; w < watchers; ++w) {
      pb::WatchRequest request;
      request.set_world_id(world);
      request.set_encoding(encoding);
      if (w == 0) request.add_requesters("probe");
      request.set_rate_hz(rate_hz);
      request.set_max_bytes_per_s(budget);
      request.set_omit_awareness(omit_awareness);
      if (nearest > 0) {
        *request.mutable_area()->mutable_point_m() = centreOf(w);
        request.mutable_area()->set_radius_m(1e6);
        request.mutable_area()->set_max_characters(nearest);
      }
      // The probe watches on the connection its Immediates go on, as an avatar client
      // would; the other watchers share kMaxConnections between them.
      all.push_back(
          std::make_unique<Watcher>(w == 0 ? (probe_apart ? connections(target, 1)[0] : channel)
                                           : watch_channels[w % watch_channels.size()],
                                    token, request));
    }
    // With --nearest: the first watcher's nearest characters (the world must stand still),
    // and the bytes of its messages by world time, to check them against --budget.
    std::set<std::string> nearest_ids;
    if (nearest > 0) {
      const pb::Vec3 c = centreOf(0);
      std::vector<std::pair<double, std::string>> by_distance;
      for (const auto& add : adds) {
        const auto& p = add.body().position_m();
        by_distance.emplace_back(std::hypot(p.x() - c.x(), p.z() - c.z()), add.character_id());
      }
      std::sort(by_distance.begin(), by_distance.end());
      const std::size_t checked =
          std::min<std::size_t>(std::min(nearest, check_nearest), by_distance.size());
      for (std::size_t i = 0; i < checked; ++i) nearest_ids.insert(by_distance[i].second);
    }
    std::vector<std::pair<double, std::size_t>> first_watcher_bytes;  // (t_s, bytes)
    std::uint64_t nearest_missing = 0;
    // --verify: a full watcher beside the probe (not counted), and the frames of some
    // ticks from both, compared when both have them.
    std::unique_ptr<Watcher> reference;
    std::map<std::int64_t, std::vector<pb::CharacterFrame>> full_ticks, decoded_ticks;
    gazecast::client::CompactDecoder decoder;
    load_bench::Verification verification;
    const auto keep = [&](std::map<std::int64_t, std::vector<pb::CharacterFrame>>& into,
                          std::int64_t tick, std::vector<pb::CharacterFrame> frames) {
      if (tick % 15 != 0) return;
      into[tick] = std::move(frames);
      const auto& other = &into == &full_ticks ? decoded_ticks : full_ticks;
      if (const auto it = other.find(tick); it != other.end()) {
        const auto& full = &into == &full_ticks ? into[tick] : it->second;
        const auto& decoded = &into == &full_ticks ? it->second : into[tick];
        for (std::size_t i = 0; i < std::min(full.size(), decoded.size()); ++i)
          verification.compare(full[i], decoded[i]);
        verification.mismatches += full.size() != decoded.size();
        full_ticks.erase(tick);
        decoded_ticks.erase(tick);
      }
    };
    // The probe's state, published to the threads its callbacks run on before a watch
    // starts: through the mutex, since gRPC's own handoff is invisible to ThreadSanitizer.
    const auto publishProbeState = [&] { std::lock_guard lock(probe_mutex); };
    if (verify && encoding == pb::FRAME_ENCODING_COMPACT) {
      pb::WatchRequest full;
      full.set_world_id(world);
      full.set_encoding(pb::FRAME_ENCODING_FULL);
      reference = std::make_unique<Watcher>(channel, token, full);
      reference->on_message_ = [&](const pb::WatchResponse& m, Clock::time_point) {
        std::lock_guard lock(probe_mutex);
        keep(full_ticks, m.tick().tick(), {m.tick().frames().begin(), m.tick().frames().end()});
      };
      publishProbeState();
      reference->start();
    }
    all[0]->on_message_ = [&](const pb::WatchResponse& m, Clock::time_point at) {
      std::lock_guard lock(probe_mutex);
      if (reference || nearest > 0) {
        std::vector<pb::CharacterFrame> frames =
            encoding == pb::FRAME_ENCODING_COMPACT
                ? decoder.apply(m).frames
                : std::vector<pb::CharacterFrame>(m.tick().frames().begin(),
                                                  m.tick().frames().end());
        if (nearest > 0) {
          first_watcher_bytes.emplace_back(m.tick().t_s(), m.ByteSizeLong());
          std::size_t present = 0;
          for (const auto& f : frames) present += nearest_ids.contains(f.character_id());
          nearest_missing += present < nearest_ids.size();
        }
        if (reference) keep(decoded_ticks, m.tick().tick(), std::move(frames));
      }
      for (const auto& e : m.tick().events()) {
        if (e.event() != pb::EVENT_KIND_STARTED) continue;
        if (auto it = sent.find(e.request_id()); it != sent.end()) {
          latencies_ms.push_back(
              std::chrono::duration<double, std::milli>(at - it->second).count());
          sent.erase(it);
        }
      }
    };
    // The window opens once every watcher has its first message: a crowd joining at once
    // is its own cost (watchers_joined_ms), not the steady state's.
    const auto joining = Clock::now();
    publishProbeState();
    for (auto& w : all) w->start();
    const auto joined = [&] {
      return std::all_of(all.begin(), all.end(), [](const auto& w) { return w->messages_ > 0; });
    };
    while (!joined() && Clock::now() - joining < std::chrono::seconds(60)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const double joined_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - joining).count();
    for (auto& w : all) {
      w->frames_ = 0;
      w->skipped_ = 0;
      w->messages_ = 0;
      w->bytes_ = 0;
    }
    {
      std::lock_guard lock(probe_mutex);
      first_watcher_bytes.clear();
      nearest_missing = 0;
    }
    const double rss_start_mb = residentMb();
    const double cpu_start_s = cpuSeconds();
    const auto& metrics = *options.service.metrics;
    const std::uint64_t ticks_before = metrics.ticks, tick_ns_before = metrics.tick_nanoseconds,
                        step_ns_before = metrics.step_nanoseconds,
                        off_strand_ns_before = metrics.off_strand_nanoseconds;
    const auto events_before = metrics.event_written.counts();
    const auto waits_before = metrics.world_call_wait.counts();
    const auto start = Clock::now();
    int probe = 0;
    std::vector<double> immediate_call_ms;
    std::vector<std::pair<double, double>> slow_calls;  // (seconds into the window, ms)
    std::vector<double> rss_each_second_mb;  // memory through the window: flat, or growing
    while (Clock::now() - start < std::chrono::duration<double>(seconds)) {
      if (Clock::now() - start >= std::chrono::seconds(rss_each_second_mb.size() + 1)) {
        rss_each_second_mb.push_back(residentMb());
      }
      pb::ImmediateRequest request;
      request.set_world_id(world);
      request.set_character_id(adds[static_cast<std::size_t>(probe % characters)].character_id());
      request.set_request_id("probe-" + std::to_string(probe));
      request.set_requester("probe");
      // A point ahead of the character, where it walks in the columns crowd.
      const auto& body = adds[static_cast<std::size_t>(probe % characters)].body();
      const double walked_m =
          body.velocity_m_s().z() * std::chrono::duration<double>(Clock::now() - start).count();
      request.mutable_target()->mutable_location_m()->set_x(body.position_m().x() + 1.0);
      request.mutable_target()->mutable_location_m()->set_y(1.6);
      request.mutable_target()->mutable_location_m()->set_z(body.position_m().z() + walked_m + 8.0);
      pb::ImmediateResponse response;
      {
        std::lock_guard lock(probe_mutex);
        sent[request.request_id()] = Clock::now();
      }
      const auto called = Clock::now();
      stub->Immediate(authorized(token).get(), request, &response);
      // The call's own round trip: how much of Immediate-to-frame is the request's way in.
      immediate_call_ms.push_back(
          std::chrono::duration<double, std::milli>(Clock::now() - called).count());
      if (immediate_call_ms.back() > 50.0 && slow_calls.size() < 8) {
        slow_calls.emplace_back(std::chrono::duration<double>(called - start).count(),
                                immediate_call_ms.back());
      }
      if (response.outcome().outcome() != pb::OUTCOME_ACCEPTED) {
        std::lock_guard lock(probe_mutex);
        sent.erase(request.request_id());
      }
      ++probe;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    // Server time per tick (step, conversion, serialisation, fan-out), from its metrics.
    const double tick_ms =
        1e-6 * static_cast<double>(metrics.tick_nanoseconds - tick_ns_before) /
        static_cast<double>(std::max<std::uint64_t>(1, metrics.ticks - ticks_before));
    // Of that, World::step alone: the rest is the service's own cost.
    const double step_ms =
        1e-6 * static_cast<double>(metrics.step_nanoseconds - step_ns_before) /
        static_cast<double>(std::max<std::uint64_t>(1, metrics.ticks - ticks_before));
    // Of the fan-out, what is done off the world's strand (watchers with an area or a
    // budget and no requesters), after each tick: not in server_ms_per_tick, but its CPU.
    const double off_strand_ms =
        1e-6 * static_cast<double>(metrics.off_strand_nanoseconds - off_strand_ns_before) /
        static_cast<double>(std::max<std::uint64_t>(1, metrics.ticks - ticks_before));
    // Where the interactive path is decided: from the tick with a request's event to gRPC
    // done writing the message that carries it (the server's histogram, this window's).
    const auto windowP99Ms = [](const gazecast::service::LatencyHistogram& histogram,
                                auto counts_before) {
      auto window = histogram.counts();
      for (std::size_t b = 0; b < window.size(); ++b) window[b] -= counts_before[b];
      return 1e3 * gazecast::service::LatencyHistogram::quantileBound(window, 0.99);
    };
    const double event_written_p99_ms = windowP99Ms(metrics.event_written, events_before);
    // And on the request's way in: from its arrival in the server to its turn on the strand.
    const double call_wait_p99_ms = windowP99Ms(metrics.world_call_wait, waits_before);
    std::uint64_t frames = 0, skipped = 0, messages = 0, bytes = 0;
    for (auto& w : all) {
      frames += w->frames_;
      skipped += w->skipped_;
      messages += w->messages_;
      bytes += w->bytes_;
    }
    const double rss_end_mb = residentMb();
    const double cpu_s = cpuSeconds() - cpu_start_s;
    for (auto& w : all) w->stop();
    if (reference) reference->stop();
    // The first watcher's most bytes in any second of world time, and its messages.
    double max_bytes_per_s = 0.0;
    std::size_t first_messages = 0;
    {
      std::lock_guard lock(probe_mutex);
      first_messages = first_watcher_bytes.size();
      std::size_t begin = 0;
      double in_window = 0.0;
      for (const auto& [t, b] : first_watcher_bytes) {
        in_window += static_cast<double>(b);
        while (first_watcher_bytes[begin].first <= t - 1.0 + 1e-9) {
          in_window -= static_cast<double>(first_watcher_bytes[begin++].second);
        }
        max_bytes_per_s = std::max(max_bytes_per_s, in_window);
      }
    }
    pb::DeleteWorldRequest del;
    del.set_world_id(world);
    pb::DeleteWorldResponse deleted;
    stub->DeleteWorld(authorized(token).get(), del, &deleted);

    // The raw limit with messages of the same mean size, W streams at once.
    const std::uint32_t size = messages > 0 ? static_cast<std::uint32_t>(bytes / messages) : 1000;
    const auto raw_channels =
        connections("127.0.0.1:" + std::to_string(raw_port), std::min(watchers, kMaxConnections));
    std::atomic<std::uint64_t> raw_messages{0};
    std::vector<std::thread> readers;
    const double raw_seconds = std::min(seconds, 3.0);
    for (const auto& raw_channel : raw_channels) {
      readers.emplace_back([&, raw_stub = gazecast_bench::RawStream::NewStub(raw_channel)] {
        grpc::ClientContext context;
        gazecast_bench::RawRequest r;
        r.set_payload_bytes(size);
        r.set_seconds(raw_seconds);
        auto reader = raw_stub->Stream(&context, r);
        gazecast_bench::RawChunk chunk;
        while (reader->Read(&chunk)) ++raw_messages;
        reader->Finish();
      });
    }
    for (auto& t : readers) t.join();
    const double raw_per_s = static_cast<double>(raw_messages.load()) / raw_seconds;
    // And with as many raw streams as watchers, on the same connections: gRPC's own cost
    // of that many streams.
    std::atomic<std::uint64_t> raw_all_messages{0};
    const double raw_cpu_start_s = cpuSeconds();
    {
      std::vector<std::unique_ptr<gazecast_bench::RawStream::Stub>> stubs;
      for (const auto& raw_channel : raw_channels)
        stubs.push_back(gazecast_bench::RawStream::NewStub(raw_channel));
      std::vector<std::unique_ptr<RawReader>> raw_readers;
      for (int w = 0; w < watchers; ++w) {
        raw_readers.push_back(std::make_unique<RawReader>(*stubs[w % stubs.size()], size,
                                                          raw_seconds, raw_all_messages));
      }
      for (auto& r : raw_readers) r->wait();
    }
    const double raw_all_per_s = static_cast<double>(raw_all_messages.load()) / raw_seconds;
    const double raw_cpu_s = cpuSeconds() - raw_cpu_start_s;
    // Messages a second the watchers ask for.
    const double offered = std::min(rate_hz > 0.0 ? rate_hz : 60.0, 60.0) * watchers;
    const double delivered = static_cast<double>(messages) / elapsed;
    std::printf(
        "{\"world\":\"%s\",\"encoding\":\"%s\",\"bytes_per_character_frame\":%.1f,",
        world_kind.c_str(), encoding_name.c_str(),
        static_cast<double>(bytes) / static_cast<double>(std::max<std::uint64_t>(1, frames)));
    if (nearest > 0) {
      const double per_s = std::min(rate_hz > 0.0 ? rate_hz : 60.0, 60.0);
      const double due = static_cast<double>(watchers) * nearest * per_s;
      std::printf(
          "\"nearest\":%u,\"checked_nearest\":%zu,\"rate_hz\":%.0f,\"budget_bytes_per_s\":%.0f,"
          "\"due_character_frames_per_s\":%.0f,\"delivered_over_due\":%.3f,"
          "\"first_watcher_max_bytes_per_s\":%.0f,\"first_watcher_messages\":%zu,"
          "\"first_watcher_messages_missing_a_nearest\":%llu,",
          nearest, nearest_ids.size(), per_s, budget, due,
          static_cast<double>(frames) / elapsed / due, max_bytes_per_s, first_messages,
          static_cast<unsigned long long>(nearest_missing));
    }
    std::printf("\"rss_mb_start\":%.1f,\"rss_mb_end\":%.1f,\"rss_mb_each_second\":[", rss_start_mb,
                rss_end_mb);
    for (std::size_t i = 0; i < rss_each_second_mb.size(); ++i)
      std::printf("%s%.0f", i == 0 ? "" : ",", rss_each_second_mb[i]);
    std::printf("],");
    // CPU per message, the process's (server and clients) against the raw streams': less
    // at the mercy of a shared machine than messages a second.
    std::printf(
        "\"cpu_cores\":%.2f,\"cpu_us_per_message\":%.1f,\"raw_cpu_us_per_message\":%.1f,",
        cpu_s / elapsed, 1e6 * cpu_s / static_cast<double>(std::max<std::uint64_t>(1, messages)),
        1e6 * raw_cpu_s / static_cast<double>(std::max<std::uint64_t>(1, raw_all_messages.load())));
    // When the slow Immediate calls (over 50 ms) were, and how slow: bursts or a steady trickle.
    std::printf("\"watchers_joined_ms\":%.1f,\"immediate_calls_over_50ms\":[", joined_ms);
    for (std::size_t i = 0; i < slow_calls.size(); ++i)
      std::printf("%s[%.2f,%.1f]", i == 0 ? "" : ",", slow_calls[i].first, slow_calls[i].second);
    std::printf("],");
    if (reference) {
      std::printf(
          "\"verified_frames\":%llu,\"verify_mismatches\":%llu,\"max_angle_error_deg\":%.4f,"
          "\"max_position_error_m\":%.5f,",
          static_cast<unsigned long long>(verification.frames),
          static_cast<unsigned long long>(verification.mismatches), verification.angle_error_deg,
          verification.position_error_m);
    }
    std::printf(
        "\"characters\":%d,\"watchers\":%d,\"seconds\":%.2f,\"message_bytes\":%u,"
        "\"delivered_messages_per_s\":%.1f,\"delivered_character_frames_per_s\":%.0f,"
        "\"skipped_ticks\":%llu,\"offered_messages_per_s\":%.0f,"
        "\"raw_limit_messages_per_s\":%.1f,\"raw_limit_one_stream_per_watcher_messages_per_s\":%."
        "1f,\"delivered_over_min_offered_raw\":%.3f,"
        "\"immediate_to_frame_ms_p50\":%.2f,\"immediate_to_frame_ms_p90\":%.2f,"
        "\"immediate_to_frame_ms_p99\":%.2f,\"immediate_to_frame_ms_max\":%.2f,\"probes\":%zu,"
        "\"server_event_written_ms_p99_at_most\":%.2f,\"server_call_wait_ms_p99_at_most\":%.2f,"
        "\"immediate_call_ms_p99\":%.2f,"
        "\"immediate_call_ms_max\":%.2f,"
        "\"server_ms_per_tick\":%.2f,\"step_ms_per_tick\":%.2f,\"tick_over_step\":%.3f,"
        "\"off_strand_ms_per_tick\":%.2f}\n",
        characters, watchers, elapsed, size, delivered, static_cast<double>(frames) / elapsed,
        static_cast<unsigned long long>(skipped), offered, raw_per_s, raw_all_per_s,
        delivered / std::min(offered, raw_per_s), percentile(latencies_ms, 0.5),
        percentile(latencies_ms, 0.9), percentile(latencies_ms, 0.99),
        percentile(latencies_ms, 1.0), latencies_ms.size(), event_written_p99_ms, call_wait_p99_ms,
        percentile(immediate_call_ms, 0.99), percentile(immediate_call_ms, 1.0), tick_ms, step_ms,
        tick_ms / std::max(step_ms, 1e-9), off_strand_ms);
    std::fflush(stdout);
  }
  raw_server->Shutdown();
  server.shutdown();
  return 0;
}
