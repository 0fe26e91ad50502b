#pragma once
// CompactDecoder: the frames of a FRAME_ENCODING_COMPACT Watch stream, as full
// CharacterFrames. One decoder per stream: it keeps what the stream sent before, since each
// message carries only the changes (the format: CompactFrames in proto/gazecast/v1/service.proto).
// Header-only, needing only the generated messages.

#include "gazecast/v1/service.pb.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace gazecast::client {

class CompactDecoder {
 public:
  /// What one message carried, decoded.
  struct Decoded {
    std::vector<v1::CharacterFrame> frames;      // in the message's order (character order)
    std::vector<v1::AwarenessChange> awareness;  // in order of occurrence
  };

  /// How many records (character frames) the message carries, without decoding them.
  static int recordCount(const v1::CompactFrames& message) { return message.masks_size(); }

  /// Applies one message of the stream (its `compact`, at its tick) and returns what it
  /// carried. Throws std::runtime_error on a message that does not follow the format.
  Decoded apply(const v1::WatchResponse& message) {
    const v1::CompactFrames& m = message.compact();
    for (const auto& [key, id] : m.ids()) ids_[key] = id;
    for (const std::uint32_t key : m.gone()) state_.erase(key);
    Decoded out;
    const auto& r = m.records();
    int at = 0;
    const auto next = [&]() -> std::int64_t {
      if (at >= r.size()) throw std::runtime_error("compact frames: a record is cut short");
      return r[at++];
    };
    std::int64_t key = -1;
    for (const std::uint32_t mask : m.masks()) {
      key += next();
      if (key < 0 || key > UINT32_MAX || mask >> kFieldBits != 0) {
        throw std::runtime_error("compact frames: bad key or mask at value " + std::to_string(at));
      }
      State& s = state_[static_cast<std::uint32_t>(key)];
      for (int f = 0; f < kScalarFields; ++f) {
        if (mask >> f & 1) s.v[f] += next();
      }
      if (mask >> kLookedAtByBit & 1) s.looked_at_by = list(next, 1);
      if (mask >> kCollisionsBit & 1) s.collisions = list(next, 2);
      if (mask >> kHeadRollBit & 1) s.head_roll += next();
      out.frames.push_back(frame(static_cast<std::uint32_t>(key), s));
    }
    if (at != r.size()) throw std::runtime_error("compact frames: values left after the records");
    const auto& a = m.awareness();
    if (a.size() % 3 != 0) throw std::runtime_error("compact frames: awareness not in threes");
    for (int i = 0; i < a.size(); i += 3) {
      v1::AwarenessChange& change = out.awareness.emplace_back();
      change.set_tick(message.tick().tick() - a[i]);
      change.set_character_id(id(a[i + 1]));
      change.set_object_id(id(a[i + 2] >> 1));
      change.set_aware((a[i + 2] & 1) != 0);
    }
    return out;
  }

 private:
  static constexpr int kScalarFields = 22, kLookedAtByBit = 22, kCollisionsBit = 23,
                       kHeadRollBit = 24, kFieldBits = 25;
  struct State {
    std::array<std::int64_t, kScalarFields> v{};
    std::int64_t head_roll = 0;  // field 22, x100
    std::vector<std::int64_t> looked_at_by, collisions;
  };

  template <typename Next>
  static std::vector<std::int64_t> list(Next& next, int per_entry) {
    const std::int64_t count = next();
    if (count < 0 || count > 100000) throw std::runtime_error("compact frames: bad list count");
    std::vector<std::int64_t> values(static_cast<std::size_t>(count * per_entry));
    for (auto& value : values) value = next();
    return values;
  }

  const std::string& id(std::int64_t key) const {
    const auto it = ids_.find(static_cast<std::uint32_t>(key));
    if (key < 0 || it == ids_.end()) {
      throw std::runtime_error("compact frames: key " + std::to_string(key) + " has no id");
    }
    return it->second;
  }

  v1::CharacterFrame frame(std::uint32_t key, const State& s) const {
    const auto& v = s.v;
    const auto degrees = [&](int field) { return static_cast<double>(v[field]) / 100.0; };
    const auto metres = [&](int field) { return static_cast<double>(v[field]) / 1000.0; };
    v1::CharacterFrame f;
    f.set_character_id(id(key));
    // Field numbers as in CompactFrames.
    f.set_look_seq(static_cast<std::uint64_t>(v[17]));
    const std::int64_t state = v[18];
    auto* focus = f.mutable_focus();
    focus->set_kind(static_cast<v1::FocusKind>(state & 7));
    focus->set_part(static_cast<v1::CharacterPart>(state >> 11 & 7));
    if (focus->kind() == v1::FOCUS_KIND_OBJECT) focus->set_object_id(id(v[19] - 1));
    if (focus->kind() == v1::FOCUS_KIND_CHARACTER) focus->set_character_id(id(v[19] - 1));
    if (focus->kind() != v1::FOCUS_KIND_NONE) {
      focus->mutable_point_m()->set_x(metres(3));
      focus->mutable_point_m()->set_y(metres(5));
      focus->mutable_point_m()->set_z(metres(4));
    }
    f.set_source(static_cast<v1::Source>(state >> 3 & 7));
    f.set_look(static_cast<v1::LookClass>(state >> 6 & 3));
    f.set_phase(static_cast<v1::Phase>(state >> 8 & 3));
    f.set_has_lids((state >> 10 & 1) != 0);
    f.mutable_left_eye()->set_yaw_deg(degrees(6));
    f.mutable_left_eye()->set_pitch_deg(degrees(9));
    f.mutable_right_eye()->set_yaw_deg(static_cast<double>(v[6] + v[12]) / 100.0);
    f.mutable_right_eye()->set_pitch_deg(static_cast<double>(v[9] + v[13]) / 100.0);
    f.mutable_head()->set_yaw_deg(degrees(7));
    f.mutable_head()->set_pitch_deg(degrees(10));
    if (state >> 14 & 1) f.mutable_head()->set_roll_deg(static_cast<double>(s.head_roll) / 100.0);
    if (const std::int64_t eyes = state >> 15 & 3) f.set_eyes_tracked(eyes == 2);  // R38
    f.set_shoulder_yaw_deg(degrees(14));
    constexpr double kRadians = std::numbers::pi / 180.0;
    const double yaw = degrees(8) * kRadians, pitch = degrees(11) * kRadians;
    f.mutable_gaze_dir()->set_x(std::cos(pitch) * std::sin(yaw));
    f.mutable_gaze_dir()->set_y(std::sin(pitch));
    f.mutable_gaze_dir()->set_z(std::cos(pitch) * std::cos(yaw));
    f.mutable_fixation_m()->set_x(metres(0));
    f.mutable_fixation_m()->set_y(metres(2));
    f.mutable_fixation_m()->set_z(metres(1));
    f.set_left_lid_closure(static_cast<double>(v[15]) / 1000.0);
    f.set_right_lid_closure(static_cast<double>(v[15] + v[16]) / 1000.0);
    if (v[20] > 0) f.set_looking_at(id(v[20] - 1));
    if (v[21] > 0) f.set_eye_contact(id(v[21] - 1));
    for (const std::int64_t k : s.looked_at_by) f.add_looked_at_by(id(k));
    for (std::size_t i = 0; i + 1 < s.collisions.size(); i += 2) {
      auto* c = f.add_collisions();
      c->set_object_id(id(s.collisions[i]));
      c->set_ttc_s(static_cast<double>(s.collisions[i + 1]) / 1000.0);
    }
    return f;
  }

  std::unordered_map<std::uint32_t, std::string> ids_;
  std::unordered_map<std::uint32_t, State> state_;
};

}  // namespace gazecast::client
