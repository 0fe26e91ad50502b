// R28 Mutual gaze: who looks at whom, and eye contact, from a tick's frames.

#include "motor/gaze_motor.hpp"
#include "world/world_impl.hpp"

#include <algorithm>

namespace gazecast {

void WorldImpl::updateMutualGaze(StepResult& r) {
  const std::size_t n = r.frames.size();
  for (Frame& f : r.frames) {
    if (f.has_focus && f.focus_kind == TargetKind::kCharacter) {
      f.looking_at = f.focus_character;
    } else {
      f.looking_at.clear();
    }
    f.eye_contact.clear();
    looked_at_slots.reclaim(f.looked_at_by);
  }
  // A character looks at one other at most: n slots serve every tick.
  looked_at_slots.trim(n);
  if (looked_at_slots.size() < n) {  // characters came: slots that fit the longest id
    std::size_t longest = 0;
    for (const auto& c : characters) longest = std::max(longest, c.id().size());
    looked_at_slots.fill(n, [longest] {
      std::string s;
      s.reserve(longest);
      return s;
    });
  }
  contacts_now.clear();
  for (std::size_t i = 0; i < n; ++i) {
    Frame& f = r.frames[i];
    if (f.looking_at.empty()) continue;
    const auto it = character_index.find(f.looking_at);
    if (it == character_index.end()) continue;
    const std::size_t j = it->second;
    Frame& other = r.frames[j];
    looked_at_slots.append(other.looked_at_by) = f.character;  // in character order
    // Both fixate within their tolerance of the other's eyes: once per pair, from the first.
    if (other.looking_at != f.character || j < i) continue;
    const auto fixates = [&](std::size_t from, std::size_t to) {
      return glm::length(r.frames[from].fixation - GazeMotor::eyeCentre(characters[to].body())) <=
             characters[from].profile().eye_contact_tolerance_m;
    };
    if (fixates(i, j) && fixates(j, i)) {
      f.eye_contact = other.character;
      other.eye_contact = f.character;
      contacts_now.emplace_back(f.character < other.character ? std::pair(i, j) : std::pair(j, i));
    }
  }
  // R28 Mutual gaze: the pairs of now against those of the last tick, both sorted by their ids.
  using Pair = std::pair<std::size_t, std::size_t>;
  const auto ids = [&](const Pair& p) {
    return std::tie(characters[p.first].id(), characters[p.second].id());
  };
  std::sort(contacts_now.begin(), contacts_now.end(),
            [&](const Pair& p, const Pair& q) { return ids(p) < ids(q); });
  const auto emit_contact = [&](const std::string& a, const std::string& b, bool started) {
    ContactChange& c = contact_slots.append(r.contacts);
    c.tick = r.tick;
    c.t = r.t;
    c.a = a;
    c.b = b;
    c.started = started;
  };
  const auto compare = [&](const std::pair<std::string, std::string>& held, const Pair& p) {
    return std::tie(held.first, held.second) <=> ids(p);
  };
  // Those that ended (held, not now), then those that began (now, not held): merge walks.
  std::size_t k = 0;
  for (const auto& held : contacts) {
    while (k < contacts_now.size() && compare(held, contacts_now[k]) > 0) ++k;
    if (k == contacts_now.size() || compare(held, contacts_now[k]) != 0)
      emit_contact(held.first, held.second, false);
  }
  k = 0;
  for (const Pair& p : contacts_now) {
    while (k < contacts.size() && compare(contacts[k], p) < 0) ++k;
    if (k == contacts.size() || compare(contacts[k], p) != 0)
      emit_contact(characters[p.first].id(), characters[p.second].id(), true);
  }
  if (r.contacts.empty()) return;  // the same pairs as before
  contacts.resize(contacts_now.size());
  for (std::size_t c = 0; c < contacts_now.size(); ++c) {
    contacts[c].first = characters[contacts_now[c].first].id();
    contacts[c].second = characters[contacts_now[c].second].id();
  }
}

}  // namespace gazecast
