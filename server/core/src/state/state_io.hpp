#pragma once
// Saving, restoring and hashing the simulation state with one description of it (Jolt's
// SaveState/RestoreState): each part's `transfer(Archive&)` names its fields once, and a
// StateWriter (bytes out), a StateReader (bytes in) or a StateHasher (via the writer's
// bytes) walks them. Raw bits, little-endian hosts; doubles keep every bit.

#include "gazecast/command.hpp"
#include "gazecast/controllers.hpp"
#include "gazecast/types.hpp"

#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace gazecast {

class StateWriter {
 public:
  static constexpr bool kReads = false;
  void raw(const void* data, std::size_t size) {
    out_.append(static_cast<const char*>(data), size);
  }
  /// The number of elements of a container about to be written.
  void count(std::size_t& n) {
    const auto v = static_cast<std::uint64_t>(n);
    raw(&v, sizeof v);
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

class StateReader {
 public:
  static constexpr bool kReads = true;
  explicit StateReader(std::string_view in) : in_(in) {}
  void raw(void* data, std::size_t size) {
    if (!ok_ || size > in_.size()) {
      ok_ = false;
      std::memset(data, 0, size);
      return;
    }
    std::memcpy(data, in_.data(), size);
    in_.remove_prefix(size);
  }
  /// A count read back; one that the remaining bytes cannot hold fails the read (so a
  /// corrupt count never allocates much).
  void count(std::size_t& n) {
    std::uint64_t v = 0;
    raw(&v, sizeof v);
    if (v > in_.size()) {
      ok_ = false;
      v = 0;
    }
    n = static_cast<std::size_t>(v);
  }
  bool ok() const { return ok_; }
  bool atEnd() const { return in_.empty(); }
  void fail() { ok_ = false; }

 private:
  std::string_view in_;
  bool ok_ = true;
};

// The value types, field by field.

// The last value of each enum the state holds (found by argument-dependent lookup; a
// class's private enum declares its own as a hidden friend). Reading past it fails the
// read, as does a bool that is neither 0 nor 1: corrupt or hostile bytes never give a
// value the code cannot handle.
constexpr TargetKind enumLast(TargetKind) { return TargetKind::kCharacter; }
constexpr CharacterPart enumLast(CharacterPart) { return CharacterPart::kBody; }
constexpr Glance enumLast(Glance) { return Glance::kGaze; }
constexpr Source enumLast(Source) { return Source::kTracked; }
constexpr EyePrivacy enumLast(EyePrivacy) { return EyePrivacy::kRaw; }
constexpr LookClass enumLast(LookClass) { return LookClass::kGaze; }
constexpr Phase enumLast(Phase) { return Phase::kFixating; }
constexpr EventKind enumLast(EventKind) { return EventKind::kActionCancelled; }
constexpr Reason enumLast(Reason) { return Reason::kActionStopped; }
constexpr ControllerKind enumLast(ControllerKind) { return ControllerKind::kReact; }
constexpr ActionRequest::Kind enumLast(ActionRequest::Kind) { return ActionRequest::Kind::kPurge; }
constexpr PurgeFilter::By enumLast(PurgeFilter::By) { return PurgeFilter::By::kTarget; }
constexpr LookRule::Match enumLast(LookRule::Match) { return LookRule::Match::kId; }

template <typename A, typename T>
requires(std::is_arithmetic_v<T> || std::is_enum_v<T>) void transfer(A& a, T& v) {
  if constexpr (A::kReads && (std::is_enum_v<T> || std::is_same_v<T, bool>)) {
    using Bits = typename std::conditional_t<std::is_enum_v<T>, std::underlying_type<T>,
                                             std::type_identity<unsigned char>>::type;
    static_assert(sizeof(Bits) == sizeof(T));
    Bits bits{};
    a.raw(&bits, sizeof bits);
    Bits last = 1;
    if constexpr (std::is_enum_v<T>) last = static_cast<Bits>(enumLast(T{}));
    bool below = false;
    if constexpr (std::is_signed_v<Bits>) below = bits < 0;
    if (below || bits > last) {
      a.fail();
      bits = 0;
    }
    v = static_cast<T>(bits);
  } else {
    a.raw(&v, sizeof v);
  }
}

template <typename A>
void transfer(A& a, std::string& s) {
  std::size_t n = s.size();
  a.count(n);
  if constexpr (A::kReads) s.resize(n);
  a.raw(s.data(), n);
}

template <typename A>
void transfer(A& a, Vec3& v) {
  transfer(a, v.x);
  transfer(a, v.y);
  transfer(a, v.z);
}

/// Whether `v` (an optional, or anything with has_value, emplace and reset) holds a value;
/// when reading, it then holds a default one or none. The caller transfers the value.
template <typename A, typename Optional>
bool transferPresence(A& a, Optional& v) {
  bool present = v.has_value();
  transfer(a, present);
  if constexpr (A::kReads) {
    if (present)
      v.emplace();
    else
      v.reset();
  }
  return present;
}

template <typename A, typename T>
void transfer(A& a, std::optional<T>& v) {
  if (transferPresence(a, v)) transfer(a, *v);
}

template <typename A, typename T>
void transfer(A& a, std::vector<T>& list) {
  std::size_t n = list.size();
  a.count(n);
  if constexpr (A::kReads) list.resize(n);
  for (auto& item : list) transfer(a, item);
}

/// Each of `values`, in order.
template <typename A, typename... T>
void fields(A& a, T&... values) {
  (transfer(a, values), ...);
}

/// Each of `parts`, in order, by its own save or load (parts that keep their state apart).
template <typename A, typename... Part>
void saveOrLoad(A& a, Part&... parts) {
  if constexpr (A::kReads) {
    (parts.load(a), ...);
  } else {
    (parts.save(a), ...);
  }
}

/// A container's count, then `each(element)` for every element (resized when reading).
template <typename A, typename T, typename Each>
void sequence(A& a, std::vector<T>& list, Each&& each) {
  std::size_t n = list.size();
  a.count(n);
  if constexpr (A::kReads) list.resize(n);
  for (T& item : list) each(item);
}

template <typename A, typename X, typename Y>
void transfer(A& a, std::pair<X, Y>& p) {
  transfer(a, p.first);
  transfer(a, p.second);
}

template <typename A>
void transfer(A& a, LookRule& r) {
  fields(a, r.match, r.name, r.p_glance, r.length_scale);
}

template <typename A>
void transfer(A& a, Profile& p) {
  for (const auto& info : profileParameters()) transfer(a, p.*(info.field));
  fields(a, p.look_rules, p.traits.curiosity, p.traits.shyness, p.traits.alertness,
         p.traits.sociability);
}

/// A shared profile: its values; read into a profile of its own (the world shares equal
/// ones again after a restore).
template <typename A>
void transfer(A& a, std::shared_ptr<const Profile>& p) {
  if constexpr (A::kReads) {
    auto read = std::make_shared<Profile>();
    transfer(a, *read);
    p = std::move(read);
  } else {
    transfer(a, const_cast<Profile&>(*p));  // a writer only reads it
  }
}

template <typename A>
void transfer(A& a, BodyPose& b) {
  fields(a, b.position_m, b.heading_deg, b.velocity_m_s, b.eye_height_m, b.ipd_m);
}

template <typename A>
void transfer(A& a, Tracking& t) {
  fields(a, t.head, t.eyes, t.eye_privacy);
}

template <typename A>
void transfer(A& a, Quat& q) {
  fields(a, q.x, q.y, q.z, q.w);
}

template <typename A>
void transfer(A& a, TrackedPose& p) {
  fields(a, p.character, p.t_s, p.head_position_m, p.head_orientation, p.left_eye_dir,
         p.right_eye_dir, p.left_lid, p.right_lid);
}

template <typename A>
void transfer(A& a, EyeAngles& e) {
  fields(a, e.yaw_deg, e.pitch_deg);
}

template <typename A>
void transfer(A& a, Target& t) {
  fields(a, t.kind, t.object_id, t.point, t.character_id, t.part);
}

template <typename A>
void transfer(A& a, Request& r) {
  fields(a, r.id, r.requester, r.target, r.glance, r.interval_s, r.min_distance_m, r.max_times,
         r.keep_head_still, r.priority, r.length_s);
}

template <typename A>
void transfer(A& a, ObjectState& o) {
  fields(a, o.id, o.position_m, o.velocity_m_s);
  auto shape = static_cast<std::uint8_t>(o.shape.index());
  transfer(a, shape);
  if constexpr (A::kReads) {
    if (shape == 0)
      o.shape = Sphere{};
    else
      o.shape = Box{};
  }
  if (auto* sphere = std::get_if<Sphere>(&o.shape)) {
    transfer(a, sphere->radius_m);
  } else {
    transfer(a, std::get<Box>(o.shape).half_extents_m);
  }
  fields(a, o.occluder, o.interest, o.tags);
}

template <typename A>
void transfer(A& a, ControllerSpec& c) {
  fields(a, c.kind, c.tag_name, c.overrides, c.action, c.within_m);
}

template <typename A>
void transfer(A& a, Event& e) {
  fields(a, e.tick, e.t, e.character, e.request, e.requester, e.kind, e.reason, e.holder,
         e.duplicate, e.action, e.period);
}

template <typename A>
void transfer(A& a, ActionRequest& r) {
  fields(a, r.kind, r.target, r.glance, r.keep_head_still, r.interval_s, r.max_times,
         r.min_distance_m, r.priority, r.length_s);
}

template <typename A>
void transfer(A& a, ActionPeriod& p) {
  fields(a, p.name, p.at_s, p.keep_head_still, p.requests);
}

template <typename A>
void transfer(A& a, ActionTemplate& t) {
  fields(a, t.name, t.targets, t.periods, t.duration_s);
}

template <typename A>
void transfer(A& a, AwarenessChange& c) {
  fields(a, c.tick, c.t, c.character, c.object, c.aware);
}

}  // namespace gazecast
