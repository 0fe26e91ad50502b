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

namespace gazecast::examples {

class CompactDecoder {
 public:
  /// Applies one message's compact frames and returns the frames it carried, in its order.
  /// Throws std::runtime_error on a message that does not follow the format.
  std::vector<v1::CharacterFrame> apply(const v1::CompactFrames& message) {
    for (const auto& [key, id] : message.ids()) ids_[key] = id;
    for (const std::uint32_t key : message.gone()) state_.erase(key);
    std::vector<v1::CharacterFrame> frames;
    const auto& r = message.records();
    int at = 0;
    const auto next = [&]() -> std::int64_t {
      if (at >= r.size()) throw std::runtime_error("compact frames: a record is cut short");
      return r[at++];
    };
    std::int64_t key = -1;
    while (at < r.size()) {
      key += next();
      const std::int64_t mask = next();
      if (key < 0 || key > UINT32_MAX || mask < 0 || mask >> kFieldBits != 0) {
        throw std::runtime_error("compact frames: bad key or mask at value " + std::to_string(at));
      }
      State& s = state_[static_cast<std::uint32_t>(key)];
      for (int f = 0; f < kScalarFields; ++f) {
        if (mask >> f & 1) s.v[f] += next();
      }
      if (mask >> kLookedAtByBit & 1) s.looked_at_by = list(next, 1);
      if (mask >> kCollisionsBit & 1) s.collisions = list(next, 2);
      frames.push_back(frame(static_cast<std::uint32_t>(key), s));
    }
    return frames;
  }

 private:
  static constexpr int kScalarFields = 22, kLookedAtByBit = 22, kCollisionsBit = 23,
                       kFieldBits = 24;
  struct State {
    std::array<std::int64_t, kScalarFields> v{};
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
    f.set_look_seq(static_cast<std::uint64_t>(v[17]));
    const std::int64_t state = v[18];
    auto* focus = f.mutable_focus();
    focus->set_kind(static_cast<v1::FocusKind>(state & 7));
    focus->set_part(static_cast<v1::CharacterPart>(state >> 11 & 7));
    if (focus->kind() == v1::FOCUS_KIND_OBJECT) focus->set_object_id(id(v[19] - 1));
    if (focus->kind() == v1::FOCUS_KIND_CHARACTER) focus->set_character_id(id(v[19] - 1));
    if (focus->kind() != v1::FOCUS_KIND_NONE) {
      focus->mutable_point_m()->set_x(metres(14));
      focus->mutable_point_m()->set_y(metres(15));
      focus->mutable_point_m()->set_z(metres(16));
    }
    f.set_source(static_cast<v1::Source>(state >> 3 & 7));
    f.set_look(static_cast<v1::LookClass>(state >> 6 & 3));
    f.set_phase(static_cast<v1::Phase>(state >> 8 & 3));
    f.set_has_lids((state >> 10 & 1) != 0);
    f.mutable_left_eye()->set_yaw_deg(degrees(0));
    f.mutable_left_eye()->set_pitch_deg(degrees(1));
    f.mutable_right_eye()->set_yaw_deg(static_cast<double>(v[0] + v[6]) / 100.0);
    f.mutable_right_eye()->set_pitch_deg(static_cast<double>(v[1] + v[7]) / 100.0);
    f.mutable_head()->set_yaw_deg(degrees(2));
    f.mutable_head()->set_pitch_deg(degrees(3));
    f.set_shoulder_yaw_deg(degrees(8));
    constexpr double kRadians = std::numbers::pi / 180.0;
    const double yaw = degrees(4) * kRadians, pitch = degrees(5) * kRadians;
    f.mutable_gaze_dir()->set_x(std::cos(pitch) * std::sin(yaw));
    f.mutable_gaze_dir()->set_y(std::sin(pitch));
    f.mutable_gaze_dir()->set_z(std::cos(pitch) * std::cos(yaw));
    f.mutable_fixation_m()->set_x(metres(9));
    f.mutable_fixation_m()->set_y(metres(10));
    f.mutable_fixation_m()->set_z(metres(11));
    f.set_left_lid_closure(static_cast<double>(v[12]) / 1000.0);
    f.set_right_lid_closure(static_cast<double>(v[12] + v[13]) / 1000.0);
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

}  // namespace gazecast::examples
