#include "social/conversation.hpp"

#include "world/world_impl.hpp"

#include "common/geometry.hpp"
#include "motor/gaze_motor.hpp"

#include <algorithm>
#include <limits>

namespace gazecast {
namespace {

// Phase lengths, log-normal by mean and standard deviation (s). Listeners: 2.7 s at the
// speaker per 0.9 s away (78 %); speakers: 2.2 s at a listener per 3.0 s away (42 %).
struct PhaseLength {
  double mean_s, sd_s;
};
constexpr PhaseLength kListenerAt{3.2, 1.4};
constexpr PhaseLength kListenerAway{0.9, 0.4};
constexpr PhaseLength kSpeakerAt{2.2, 0.9};
constexpr PhaseLength kSpeakerAway{3.0, 1.2};
// An aversion looks this far beside and below the partner's eyes (deg).
constexpr double kAversionYawMinDeg = 15.0, kAversionYawMaxDeg = 30.0;
constexpr double kAversionPitchMinDeg = 5.0, kAversionPitchMaxDeg = 15.0;

}  // namespace

Conversation::Conversation(std::string id, const std::vector<std::string>& members,
                           std::string speaker, std::uint64_t world_seed)
    : id_(std::move(id)),
      requester_("conversation:" + id_),
      speaker_(std::move(speaker)),
      rng_(world_seed, "conversation/" + id_) {
  for (const auto& m : members) members_.push_back({m, false, 0.0, true, {}, 0});
}

std::vector<std::string> Conversation::members() const {
  std::vector<std::string> ids;
  for (const auto& m : members_) ids.push_back(m.id);
  return ids;
}

bool Conversation::hasMember(const std::string& character) const {
  return std::any_of(members_.begin(), members_.end(),
                     [&](const Member& m) { return m.id == character; });
}

void Conversation::setSpeaker(std::string speaker) {
  speaker_ = std::move(speaker);
  for (auto& m : members_) {
    m.due = true;
    // Everyone looks to the new speaker; the new speaker looks away first.
    m.at_partner = m.id == speaker_;
  }
}

void Conversation::removeMember(const std::string& character) {
  std::erase_if(members_, [&](const Member& m) { return m.id == character; });
  if (speaker_ == character) setSpeaker({});
}

std::string Conversation::choosePartner(const Member& m) {
  if (!speaker_.empty() && m.id != speaker_) return speaker_;  // a listener: the speaker
  std::vector<const std::string*> others;
  for (const auto& other : members_) {
    if (other.id != m.id && other.id != m.partner) others.push_back(&other.id);
  }
  if (others.empty()) return m.partner;  // a dyad: the one other member again
  return *others[rng_.index(others.size())];
}

void Conversation::beginPhase(Member& m, AttentionManager& character,
                              const std::unordered_map<std::string, std::size_t>& index,
                              std::vector<AttentionManager>& characters, const WorldView& view,
                              const Emitter& emit) {
  const bool speaking = speaker_.empty() || m.id == speaker_;
  const bool at_partner = !m.at_partner;  // phases alternate; setSpeaker primes the first
  const std::string partner = choosePartner(m);
  const auto it = index.find(partner);
  if (it == index.end()) return;
  const PhaseLength length = speaking ? (at_partner ? kSpeakerAt : kSpeakerAway)
                                      : (at_partner ? kListenerAt : kListenerAway);
  const double length_s = rng_.logNormalMeanSd(length.mean_s, length.sd_s);

  Request request;
  request.id = id_ + ":" + std::to_string(m.looks + 1);
  request.requester = requester_;
  request.glance = Glance::kGaze;
  request.min_distance_m = -std::numeric_limits<double>::infinity();  // beside, too
  request.length_s = length_s;
  if (at_partner) {
    request.target = Target::character(partner);
  } else {
    // An aversion: beside and below the partner's eyes, at their distance.
    const Vec3 eye = GazeMotor::eyeCentre(character.body());
    const Vec3 to = GazeMotor::eyeCentre(characters[it->second].body()) - eye;
    const auto direction = geom::yawPitchOf(to);
    const double side = rng_.bernoulli(0.5) ? 1.0 : -1.0;
    const double yaw =
        direction.yaw_deg + side * rng_.uniform(kAversionYawMinDeg, kAversionYawMaxDeg);
    const double pitch =
        direction.pitch_deg - rng_.uniform(kAversionPitchMinDeg, kAversionPitchMaxDeg);
    request.target = Target::location(eye + geom::directionOf(yaw, pitch) * glm::length(to));
  }
  const SubmitOutcome outcome = character.submitImmediate(request, view, emit);
  if (outcome.kind == EventKind::kLockBusy) return;  // still due: asked again next tick
  ++m.looks;
  m.due = false;
  m.at_partner = at_partner;
  m.phase_end_t = view.t + length_s;
  if (at_partner) m.partner = partner;
}

void Conversation::step(std::vector<AttentionManager>& characters,
                        const std::unordered_map<std::string, std::size_t>& index,
                        const WorldView& view, const Emitter& emit) {
  for (auto& m : members_) {
    if (!m.due && view.t < m.phase_end_t) continue;
    const auto it = index.find(m.id);
    if (it != index.end()) beginPhase(m, characters[it->second], index, characters, view, emit);
  }
}

// R29 Conversation gaze: the world's side, ending a conversation and leaving one.
void WorldImpl::endConversation(const std::string& id, const Emitter& emit) {
  Conversation* conversation = findConversation(id);
  for (const auto& member : conversation->members()) {
    if (AttentionManager* c = find(member))
      c->endRequestsOf(conversation->requester(), Reason::kConversationEnded, emit);
  }
  conversations.erase(conversations.begin() + (conversation - conversations.data()));
}

void WorldImpl::leaveConversations(const std::string& character, const Emitter& emit) {
  for (std::size_t i = 0; i < conversations.size(); ++i) {
    Conversation& conversation = conversations[i];
    if (!conversation.hasMember(character)) continue;
    conversation.removeMember(character);
    if (conversation.members().size() < 2) endConversation(conversation.id(), emit);
    return;  // one conversation at a time
  }
}

}  // namespace gazecast
