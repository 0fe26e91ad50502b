#pragma once
/// JSON-lines output of a run: one object per line for every event, awareness change and
/// frame, with keys in a fixed order (the format is a contract, see scenes/README.md).

#include "gazecast/types.hpp"

#include <nlohmann/json.hpp>

#include <ostream>

namespace gazecast {

/// {"type":"frame","tick","t","character","look_seq","focus",...}; t = tick / tick_hz.
nlohmann::ordered_json frameToJson(const Frame& frame, double tick_hz);
/// {"type":"event","tick","t","character","request","requester","event","reason"?,"holder"?}
nlohmann::ordered_json eventToJson(const Event& event, double tick_hz);
/// {"type":"aware","tick","t","character","object","aware"}
nlohmann::ordered_json awarenessToJson(const AwarenessChange& change, double tick_hz);
/// R28: a `contact` line, eye contact begun or ended between two characters.
nlohmann::ordered_json contactToJson(const ContactChange& change, double tick_hz);

/// Writes StepResults as JSON lines: a tick's events, then its awareness changes, then its
/// frames, each in the order the StepResult holds them.
class JsonLinesWriter {
 public:
  JsonLinesWriter(std::ostream& out, double tick_hz) : out_(out), tick_hz_(tick_hz) {}
  void write(const StepResult& result);

 private:
  void line(const nlohmann::ordered_json& value);

  std::ostream& out_;
  double tick_hz_;
};

}  // namespace gazecast
