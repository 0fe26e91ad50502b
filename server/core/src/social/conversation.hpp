#pragma once
// R29 Conversation gaze: a conversation groups characters and names who speaks; its members' gaze
// follows human dyad and group data. Listeners look at the speaker about 75 % of the time and
// speakers at a listener about 40 % (Argyle & Cook 1976), in episodes of one to three
// seconds (Rogers et al. 2018), speakers averting regularly (Andrist et al. 2014), and at a
// turn change everyone looks to the new speaker while the new speaker looks away first.
// The policy is a pair of alternating phases per member (at a partner, away), each an
// immediate request of the requester "conversation:ID" whose look lasts the phase.

#include "attention/attention_manager.hpp"
#include "common/rng.hpp"
#include "world/world_view.hpp"

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace gazecast {

class StateReader;
class StateWriter;

class Conversation {
 public:
  Conversation(std::string id, const std::vector<std::string>& members, std::string speaker,
               std::uint64_t world_seed);

  const std::string& id() const { return id_; }
  /// The requester of the members' conversational looks.
  const std::string& requester() const { return requester_; }
  const std::string& speaker() const { return speaker_; }
  std::vector<std::string> members() const;
  bool hasMember(const std::string& character) const;

  /// A turn change: every member's next look is due at once (listeners to the new speaker,
  /// the new speaker away). Empty: nobody speaks, every member behaves like a speaker.
  void setSpeaker(std::string speaker);
  /// The member left the world (its own requests were cancelled with it).
  void removeMember(const std::string& character);

  /// Before the characters step: each member whose phase is over gets its next look.
  void step(std::vector<AttentionManager>& characters,
            const std::unordered_map<std::string, std::size_t>& index, const WorldView& view,
            const Emitter& emit);

  template <typename Archive>
  void transfer(Archive& a);

 private:
  struct Member {
    std::string id;
    bool at_partner = false;   // the phase under way
    double phase_end_t = 0.0;  // when the next phase is due
    bool due = true;           // next phase due now (start, turn change, lock busy)
    std::string partner;       // whom the last at-partner phase looked at
    std::uint64_t looks = 0;   // numbers the member's requests
  };

  void beginPhase(Member& m, AttentionManager& character,
                  const std::unordered_map<std::string, std::size_t>& index,
                  std::vector<AttentionManager>& characters, const WorldView& view,
                  const Emitter& emit);
  std::string choosePartner(const Member& m);

  std::string id_, requester_, speaker_;
  std::vector<Member> members_;
  Rng rng_;
};

}  // namespace gazecast
