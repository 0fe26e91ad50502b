#pragma once
// A character's monitors (R4 Monitor scheduling, R5 Monitor removal), in order of submission,
// stored as the tick walks them. R5 checks every monitor every tick and R4 compares when
// each was last chosen, so what those two read (the target's kind and where it was found,
// the minimum distance, the interval, when it was last chosen) sits in one packed array of
// schedules. Each monitor's request, with its strings, sits in a parallel array that only
// submitting, choosing, events, purges and saving read.

#include "gazecast/types.hpp"
#include "world/world_view.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace gazecast {

class StateReader;
class StateWriter;

class MonitorTable {
 public:
  /// What R4 and R5 read of one monitor.
  struct Schedule {
    TargetHint hint;  // where R5's check found the target last tick
    double min_distance_m = 0.0;
    double interval_s = 0.0;
    double last_chosen_t = 0.0;  // meaningful once chosen
    int times_looked = 0;
    TargetKind kind = TargetKind::kLocation;
    CharacterPart part = CharacterPart::kEyes;
    bool chosen = false;  // never chosen yet: due at once (R4)

    std::optional<double> lastChosen() const {
      return chosen ? std::optional<double>(last_chosen_t) : std::nullopt;
    }
  };

  std::size_t size() const { return requests_.size(); }
  bool empty() const { return requests_.empty(); }
  const Request& request(std::size_t i) const { return requests_[i]; }
  Schedule& schedule(std::size_t i) { return schedules_[i]; }
  const Schedule& schedule(std::size_t i) const { return schedules_[i]; }
  const std::vector<Request>& requests() const { return requests_; }

  /// The monitor of this request id, or size().
  std::size_t find(const std::string& request_id) const {
    for (std::size_t i = 0; i < requests_.size(); ++i) {
      if (requests_[i].id == request_id) return i;
    }
    return requests_.size();
  }
  /// A new monitor, due at once (R4), its target found where `hint` says.
  void add(Request request, const TargetHint& hint) {
    schedules_.push_back(scheduleOf(request, hint));
    requests_.push_back(std::move(request));
  }
  /// Takes monitor `i` out, handing back its request (for its event, and its buffers).
  Request remove(std::size_t i) {
    Request request = std::move(requests_[i]);
    requests_.erase(requests_.begin() + static_cast<std::ptrdiff_t>(i));
    schedules_.erase(schedules_.begin() + static_cast<std::ptrdiff_t>(i));
    return request;
  }
  void clear() {
    requests_.clear();
    schedules_.clear();
  }

  /// Each monitor's request, when it was last chosen and how often it was looked at: the
  /// schedules derive from them on loading (state_io.cpp).
  void save(StateWriter& out) const;
  void load(StateReader& in);

 private:
  static Schedule scheduleOf(const Request& request, const TargetHint& hint) {
    Schedule s;
    s.hint = hint;
    s.min_distance_m = request.min_distance_m;
    s.interval_s = request.interval_s;
    s.kind = request.target.kind;
    s.part = request.target.part;
    return s;
  }
  template <typename Archive>
  void transfer(Archive& a);

  std::vector<Schedule> schedules_;  // parallel to requests_
  std::vector<Request> requests_;
};

}  // namespace gazecast
