#pragma once
// R33 Action templates: an action under way on one character: its periods start at their times (or
// when the client advances it), each submitting its tagged requests on the bound targets, and it
// ends once, with ACTION_ENDED or ACTION_CANCELLED.

#include "attention/attention_manager.hpp"
#include "world/world_view.hpp"

#include "gazecast/action.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gazecast {

class ActionRun {
 public:
  ActionRun() = default;
  /// `bound` holds a target per template target, in the template's order.
  ActionRun(std::string character, ActionTemplate action, std::string requester,
            std::vector<Target> bound, std::int64_t start_tick);

  const std::string& character() const { return character_; }
  const std::string& name() const { return action_.name; }
  const ActionTemplate& definition() const { return action_; }
  /// Who hears ACTION_STARTED, PERIOD_STARTED and the terminal event.
  const std::string& requester() const { return requester_; }
  /// The requester of the requests the action makes ("action:NAME").
  const std::string& requestRequester() const { return request_requester_; }
  /// The period under way ("" before the first).
  std::string currentPeriod() const;
  const std::vector<Target>& bound() const { return bound_; }

  /// ACTION_STARTED, when the action is created.
  void announce(const Emitter& emit) const;
  /// AdvanceAction: the next period starts at the next step (past the last, it ends).
  void advance() { ++advances_; }
  /// False once the advances waiting for their tick would end the action already.
  bool canAdvance() const { return advances_ + periods_started_ <= action_.periods.size(); }
  /// One tick: the periods due start, then the end is checked. True when the action ended
  /// (ACTION_ENDED sent, its monitors removed, the head released); the caller drops it.
  bool step(AttentionManager& character, const WorldView& view, const Emitter& emit,
            double tick_hz);
  /// ACTION_CANCELLED with the reason, the head released; `character` (null when it left
  /// the world) has the action's requests ended first when `end_requests` is set.
  void cancel(AttentionManager* character, Reason reason, bool end_requests, const Emitter& emit);

  /// What a restored run holds that no command could have made, or nothing.
  std::optional<std::string> restoredError(std::int64_t next_tick) const;

  template <typename Archive>
  void transfer(Archive& a);

 private:
  void startPeriod(AttentionManager& character, const WorldView& view, const Emitter& emit);
  void releaseHead(AttentionManager* character);
  void emitOwn(EventKind kind, Reason reason, const std::string& period, const Emitter& emit) const;

  std::string character_, requester_, request_requester_;
  ActionTemplate action_;
  std::vector<Target> bound_;
  std::int64_t start_tick_ = 0;
  std::uint32_t periods_started_ = 0;
  std::uint32_t advances_ = 0;  // AdvanceAction calls not yet taken
  bool holding_head_ = false;
  std::uint64_t requests_ = 0;                  // numbers the action's request ids
  std::vector<std::string> last_period_looks_;  // immediate requests of the period under way
};

}  // namespace gazecast
