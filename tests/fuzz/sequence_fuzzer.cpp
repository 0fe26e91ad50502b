// Command streams from the fuzzer's bytes: each byte string is a stream of Immediate,
// Monitor, Purge, object and character removals and ticks, ended (as DeleteWorld or a
// shutdown) where the bytes run out. Invariants: no crash, no sanitizer report, every
// request ends with exactly one terminal event (R15), and the same bytes give the same
// events and the same state hash.

#include "command_stream.hpp"

#include <fuzzer/FuzzedDataProvider.h>

#include <cstdio>

namespace {

// The choices of a command stream, taken from the fuzzer's bytes: a byte or two each, so
// that the world's setup (some 30 choices) leaves most of an input to the commands. (With
// ConsumeProbability<double>, eight bytes a choice, the setup alone ate 128 bytes and no
// command ever ran.)
class FuzzChoices {
 public:
  FuzzChoices(const std::uint8_t* data, std::size_t size) : bytes_(data, size) {}
  double uniform() { return bytes_.ConsumeIntegral<std::uint16_t>() / 65536.0; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  std::size_t index(std::size_t n) { return bytes_.ConsumeIntegralInRange<std::size_t>(0, n - 1); }
  bool bernoulli(double p) { return bytes_.ConsumeIntegral<std::uint8_t>() < p * 256.0; }
  bool more() { return bytes_.remaining_bytes() > 0; }

 private:
  FuzzedDataProvider bytes_;
};

[[noreturn]] void violated(const std::string& what) {
  std::fprintf(stderr, "invariant violated: %s\n", what.c_str());
  __builtin_trap();
}

// Small and short: two characters and four objects are enough for every interleaving of
// requests, locks and removals, and keep each input cheap.
constexpr gazecast::testing::StreamShape kShape{
    .objects = 4, .characters = 2, .max_ticks_between = 4};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gazecast::testing;
  FuzzChoices first_choices(data, size), second_choices(data, size);
  const CommandStream first = playCommandStream(first_choices, 7, kShape);
  if (auto violation = checkTerminalEvents(first).violation) violated(*violation);
  const CommandStream second = playCommandStream(second_choices, 7, kShape);
  if (second.state_hash != first.state_hash) violated("same bytes, another state hash");
  if (second.events.size() != first.events.size()) violated("same bytes, other events");
  for (std::size_t i = 0; i < first.events.size(); ++i) {
    const gazecast::Event &a = first.events[i], &b = second.events[i];
    if (a.tick != b.tick || a.kind != b.kind || a.request != b.request ||
        a.character != b.character || a.reason != b.reason) {
      violated("same bytes, event " + std::to_string(i) + " differs");
    }
  }
  return 0;
}
