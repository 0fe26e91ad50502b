#include "compact_frames.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gazecast::service::compact {
namespace {

constexpr double kPerDegree = 100.0;  // hundredths of a degree
constexpr double kPerMetre = 1000.0;  // millimetres
constexpr double kPerClosure = 1000.0;
constexpr double kPerSecond = 1000.0;  // a collision's time to contact in ms

// Rounded to the nearest integer; the core's numbers are finite and far inside the clamp,
// which only keeps llround defined.
std::int64_t quantum(double value, double per_unit) {
  if (!std::isfinite(value)) return 0;
  return std::llround(std::clamp(value * per_unit, -1e15, 1e15));
}

constexpr double kDegrees = 180.0 / std::numbers::pi;

}  // namespace

std::uint32_t Keys::keyOf(const std::string& id) {
  const auto [it, added] = keys_.try_emplace(id, static_cast<std::uint32_t>(keys_.size()));
  if (added) ids_.push_back(&it->first);
  return it->second;
}

void Keys::countListChanges(std::uint32_t key, Quantised& q) {
  Lists& last = lists_[key];
  if (q.looked_at_by != last.looked_at_by) {
    last.looked_at_by = q.looked_at_by;
    ++last.looked_at_by_changes;
  }
  if (q.collisions != last.collisions) {
    last.collisions = q.collisions;
    ++last.collisions_changes;
  }
  q.looked_at_by_changes = last.looked_at_by_changes;
  q.collisions_changes = last.collisions_changes;
}

const std::string* TickFrames::findName(std::uint32_t key) const {
  const auto it =
      std::lower_bound(names.begin(), names.end(), key,
                       [](const auto& entry, std::uint32_t k) { return entry.first < k; });
  return it != names.end() && it->first == key ? &it->second : nullptr;
}

const std::string& TickFrames::nameOf(std::uint32_t key) const {
  return *findName(key);  // every key a frame of this tick uses is named
}

TickFrames quantise(const pb::WorldTick& tick, const std::vector<pb::AwarenessChange>& awareness,
                    Keys& keys) {
  TickFrames out;
  out.character_keys.reserve(static_cast<std::size_t>(tick.frames_size()));
  out.frames.resize(static_cast<std::size_t>(tick.frames_size()));
  // Each key's name once: a tick uses some keys many times (focus, looked_at_by...).
  std::vector<std::pair<std::uint32_t, std::string>> names;
  std::vector<bool> named;
  const auto keyOf = [&](const std::string& id) {
    const std::uint32_t key = keys.keyOf(id);
    if (key >= named.size()) named.resize(std::max<std::size_t>(key + 1, 2 * named.size()));
    if (!named[key]) {
      named[key] = true;
      names.emplace_back(key, id);
    }
    return key;
  };
  for (const pb::CharacterFrame& f : tick.frames())
    out.character_keys.push_back(keyOf(f.character_id()));
  for (const pb::AwarenessChange& a : awareness) {
    out.awareness.push_back({a.tick(), keyOf(a.character_id()), keyOf(a.object_id()), a.aware()});
    out.awareness_by_character.emplace_back(out.awareness.back().character,
                                            static_cast<std::uint32_t>(out.awareness.size() - 1));
  }
  std::sort(out.awareness_by_character.begin(), out.awareness_by_character.end());
  for (int i = 0; i < tick.frames_size(); ++i) {
    const pb::CharacterFrame& f = tick.frames(i);
    Quantised& q = out.frames[static_cast<std::size_t>(i)];
    auto& v = q.values;
    v[kLeftEyeYaw] = quantum(f.left_eye().yaw_deg(), kPerDegree);
    v[kLeftEyePitch] = quantum(f.left_eye().pitch_deg(), kPerDegree);
    v[kHeadYaw] = quantum(f.head().yaw_deg(), kPerDegree);
    v[kHeadPitch] = quantum(f.head().pitch_deg(), kPerDegree);
    const pb::Vec3& g = f.gaze_dir();
    v[kGazeYaw] = quantum(std::atan2(g.x(), g.z()) * kDegrees, kPerDegree);
    v[kGazePitch] = quantum(std::asin(std::clamp(g.y(), -1.0, 1.0)) * kDegrees, kPerDegree);
    v[kRightEyeYawMinusLeft] = quantum(f.right_eye().yaw_deg(), kPerDegree) - v[kLeftEyeYaw];
    v[kRightEyePitchMinusLeft] = quantum(f.right_eye().pitch_deg(), kPerDegree) - v[kLeftEyePitch];
    v[kShoulderYaw] = quantum(f.shoulder_yaw_deg(), kPerDegree);
    v[kFixationX] = quantum(f.fixation_m().x(), kPerMetre);
    v[kFixationY] = quantum(f.fixation_m().y(), kPerMetre);
    v[kFixationZ] = quantum(f.fixation_m().z(), kPerMetre);
    v[kLeftLid] = quantum(f.left_lid_closure(), kPerClosure);
    v[kRightLidMinusLeft] = quantum(f.right_lid_closure(), kPerClosure) - v[kLeftLid];
    const pb::Focus& focus = f.focus();
    v[kFocusX] = quantum(focus.point_m().x(), kPerMetre);
    v[kFocusY] = quantum(focus.point_m().y(), kPerMetre);
    v[kFocusZ] = quantum(focus.point_m().z(), kPerMetre);
    v[kLookSeq] = static_cast<std::int64_t>(f.look_seq());
    // R36, R38: whether the head has a roll, and where tracked eyes come from (0: not tracked).
    const int eyes = f.has_eyes_tracked() ? (f.eyes_tracked() ? 2 : 1) : 0;
    v[kState] = focus.kind() | f.source() << 3 | f.look() << 6 | f.phase() << 8 |
                (f.has_lids() ? 1 : 0) << 10 | focus.part() << 11 |
                (f.head().has_roll_deg() ? 1 : 0) << 14 | eyes << 15;
    q.head_roll = f.head().has_roll_deg() ? quantum(f.head().roll_deg(), kPerDegree) : 0;
    if (focus.kind() == pb::FOCUS_KIND_OBJECT) {
      v[kFocusKey] = keyOf(focus.object_id()) + 1;
    } else if (focus.kind() == pb::FOCUS_KIND_CHARACTER) {
      v[kFocusKey] = keyOf(focus.character_id()) + 1;
    }
    if (!f.looking_at().empty()) v[kLookingAtKey] = keyOf(f.looking_at()) + 1;
    if (!f.eye_contact().empty()) v[kEyeContactKey] = keyOf(f.eye_contact()) + 1;
    for (const std::string& id : f.looked_at_by()) q.looked_at_by.push_back(keyOf(id));
    for (const pb::CollisionCourse& c : f.collisions()) {
      q.collisions.push_back(keyOf(c.object_id()));
      q.collisions.push_back(quantum(c.ttc_s(), kPerSecond));
    }
    keys.countListChanges(out.character_keys[static_cast<std::size_t>(i)], q);
  }
  std::sort(names.begin(), names.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  out.names = std::move(names);
  return out;
}

void StreamEncoder::name(const TickFrames& tick, std::uint32_t key, pb::CompactFrames* out) {
  if (key >= named_.size()) named_.resize(std::max<std::size_t>(key + 1, named_.size() * 2));
  if (named_[key]) return;
  named_[key] = true;
  (*out->mutable_ids())[key] = tick.nameOf(key);
}

void StreamEncoder::name(const TickFrames& tick, std::int64_t key_plus_one,
                         pb::CompactFrames* out) {
  if (key_plus_one > 0) name(tick, static_cast<std::uint32_t>(key_plus_one - 1), out);
}

namespace {

// The record of `now` against `before`: returns its mask and hands each value, in wire
// order, to `value`, and each key the record refers to, to `uses`.
template <typename Value, typename Uses, typename Before>
std::uint32_t diffRecord(const Quantised& now, const Before& before, Value value, Uses uses) {
  std::uint32_t mask = 0;
  for (int f = 0; f < kScalarFields; ++f) {
    if (now.values[f] == before.values[f]) continue;
    mask |= 1u << f;
    value(now.values[f] - before.values[f]);
    if (f >= kFocusKey && now.values[f] > 0) {  // the three key fields: key + 1
      uses(static_cast<std::uint32_t>(now.values[f] - 1));
    }
  }
  // The lists by their change counts: `before` is a stream's memory of what it sent.
  if (now.looked_at_by_changes != before.looked_at_by_changes) {
    mask |= 1u << kLookedAtByBit;
    value(static_cast<std::int64_t>(now.looked_at_by.size()));
    for (const std::int64_t k : now.looked_at_by) {
      uses(static_cast<std::uint32_t>(k));
      value(k);
    }
  }
  if (now.collisions_changes != before.collisions_changes) {
    mask |= 1u << kCollisionsBit;
    value(static_cast<std::int64_t>(now.collisions.size() / 2));
    for (std::size_t i = 0; i < now.collisions.size(); i += 2) {
      uses(static_cast<std::uint32_t>(now.collisions[i]));
      value(now.collisions[i]);
      value(now.collisions[i + 1]);
    }
  }
  if (now.head_roll != before.head_roll) {  // R36, after the lists
    mask |= 1u << kHeadRollBit;
    value(now.head_roll - before.head_roll);
  }
  return mask;
}

std::size_t varintBytes(std::uint64_t v) {
  std::size_t n = 1;
  for (; v >= 0x80; v >>= 7) ++n;
  return n;
}

std::size_t zigzagBytes(std::int64_t v) {
  return varintBytes((static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63));
}

// A map entry of `ids`: its tag and length, the key's and the value's tags, lengths, bytes.
std::size_t idEntryBytes(std::uint32_t key, const std::string& id) {
  return 4 + varintBytes(key) + varintBytes(id.size()) + id.size();
}

}  // namespace

void StreamEncoder::record(const TickFrames& tick, std::uint32_t index, std::int64_t& last_key,
                           pb::CompactFrames* out) {
  const std::uint32_t key = tick.character_keys[index];
  const Quantised& now = tick.frames[index];
  Sent& sent = sent_[key];  // a character new to the stream starts from zeros
  sent.epoch = epoch_;
  name(tick, key, out);
  auto& records = *out->mutable_records();
  records.Add(static_cast<std::int64_t>(key) - last_key);
  last_key = key;
  const std::uint32_t mask = diffRecord(
      now, sent, [&](std::int64_t v) { records.Add(v); },
      [&](std::uint32_t k) { name(tick, k, out); });
  out->add_masks(mask);
  sent.values = now.values;
  sent.head_roll = now.head_roll;
  sent.looked_at_by_changes = now.looked_at_by_changes;
  sent.collisions_changes = now.collisions_changes;
}

std::size_t StreamEncoder::recordBytes(const TickFrames& tick, std::uint32_t index) const {
  static const Sent kNeverSent;
  const std::uint32_t key = tick.character_keys[index];
  const auto it = sent_.find(key);
  const Sent& before = it == sent_.end() ? kNeverSent : it->second;
  const auto unnamed = [&](std::uint32_t k) { return k >= named_.size() || !named_[k]; };
  // The key's step from the record before it is at most the largest key of the tick.
  std::size_t bytes = zigzagBytes(tick.names.empty() ? 0 : tick.names.back().first + 1);
  if (unnamed(key)) bytes += idEntryBytes(key, tick.nameOf(key));
  const std::uint32_t mask = diffRecord(
      tick.frames[index], before, [&](std::int64_t v) { bytes += zigzagBytes(v); },
      [&](std::uint32_t k) {
        if (unnamed(k)) bytes += idEntryBytes(k, tick.nameOf(k));
      });
  return bytes + varintBytes(mask);
}

void StreamEncoder::encode(const TickFrames& tick, std::span<const std::uint32_t> indices,
                           std::span<const std::uint32_t> kept, pb::CompactFrames* out) {
  ++epoch_;
  std::int64_t last_key = -1;
  for (const std::uint32_t i : indices) record(tick, i, last_key, out);
  std::size_t seen = indices.size();
  for (const std::uint32_t i : kept) {
    if (const auto it = sent_.find(tick.character_keys[i]); it != sent_.end()) {
      it->second.epoch = epoch_;
      ++seen;
    }
  }
  if (seen == sent_.size()) return;
  for (auto it = sent_.begin(); it != sent_.end();) {
    if (it->second.epoch == epoch_) {
      ++it;
      continue;
    }
    out->add_gone(it->first);
    sent_.erase(it++);  // a flat map's erase leaves the next iterator valid
  }
  // gone in key order: the same state gives the same bytes
  std::sort(out->mutable_gone()->begin(), out->mutable_gone()->end());
}

void StreamEncoder::encodeAll(const TickFrames& tick, pb::CompactFrames* out) {
  all_.resize(tick.frames.size());
  for (std::uint32_t i = 0; i < all_.size(); ++i) all_[i] = i;
  sent_.reserve(all_.size());  // a new stream's first message: one allocation, no rehashes
  encode(tick, all_, {}, out);
}

void StreamEncoder::queueAwareness(const TickFrames& tick, std::size_t i, pb::CompactFrames* out) {
  const KeyedAwareness& a = tick.awareness[i];
  name(tick, a.character, out);
  name(tick, a.object, out);
  out->add_awareness(a.tick);
  out->add_awareness(a.character);
  out->add_awareness(std::int64_t{a.object} * 2 + (a.aware ? 1 : 0));
}

void StreamEncoder::nameAsIn(const StreamEncoder& other, const Keys& keys, pb::CompactFrames* out) {
  if (named_.size() < other.named_.size()) named_.resize(other.named_.size());
  for (std::uint32_t key = 0; key < other.named_.size(); ++key) {
    if (!other.named_[key] || named_[key]) continue;
    named_[key] = true;
    (*out->mutable_ids())[key] = keys.idOf(key);
  }
}

void StreamEncoder::agesAt(std::int64_t message_tick, pb::CompactFrames* out) {
  auto& entries = *out->mutable_awareness();
  for (int i = 0; i < entries.size(); i += 3) entries[i] = message_tick - entries[i];
}

}  // namespace gazecast::service::compact
