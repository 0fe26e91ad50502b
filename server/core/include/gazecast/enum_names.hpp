#pragma once
/// Every named enum of the core mapped once: the canonical names of its values, in the
/// enum's order (a value's name is at its index). The core's toString and parsers read them
/// (common/types.cpp, attention/controllers.cpp), and the service derives each wire (proto)
/// value from the same names (server/service/wire_enum.hpp), so a value's name is written in
/// one place.

#include "gazecast/action.hpp"
#include "gazecast/controllers.hpp"
#include "gazecast/status.hpp"
#include "gazecast/types.hpp"

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace gazecast {

/// The names of an enum's values 0 to `last`, in order. Naming the last value makes a table
/// with a name missing or too many fail to compile.
template <auto last, std::size_t N>
consteval std::array<std::string_view, N> namesThrough(const std::string_view (&names)[N]) {
  static_assert(N == static_cast<std::size_t>(last) + 1, "one name for each value");
  return std::to_array(names);
}

/// Specialised below for every named enum (empty: the enum has no names).
template <typename E>
inline constexpr std::array<std::string_view, 0> kEnumNames{};

// R1 Channel priority: the channels a look comes from.
template <>
inline constexpr auto kEnumNames<Source> =
    namesThrough<Source::kTracked>({"immediate", "monitor", "undirected", "peripheral", "tracked"});
// R39 Gaze privacy.
template <>
inline constexpr auto kEnumNames<EyePrivacy> = namesThrough<EyePrivacy::kRaw>({"FILTERED", "RAW"});
template <>
inline constexpr auto kEnumNames<LookClass> = namesThrough<LookClass::kGaze>({"glance", "gaze"});
template <>
inline constexpr auto kEnumNames<Phase> = namesThrough<Phase::kFixating>({"shifting", "fixating"});
template <>
inline constexpr auto kEnumNames<TargetKind> =
    namesThrough<TargetKind::kCharacter>({"object", "location", "local", "character"});
// R26 Characters as targets: where on a character a look lands.
template <>
inline constexpr auto kEnumNames<CharacterPart> =
    namesThrough<CharacterPart::kBody>({"eyes", "head", "body"});
template <>
inline constexpr auto kEnumNames<Glance> = namesThrough<Glance::kGaze>({"DONT_CARE", "GLANCE",
                                                                        "GAZE"});
// R15 Request events, and R33 Action templates' own events.
template <>
inline constexpr auto kEnumNames<EventKind> = namesThrough<EventKind::kActionCancelled>(
    {"ACCEPTED", "LOCK_BUSY", "REJECTED", "STARTED", "ARRIVED", "ENDED", "SKIPPED",
     "MONITOR_REMOVED", "CANCELLED", "ACTION_STARTED", "PERIOD_STARTED", "ACTION_ENDED",
     "ACTION_CANCELLED"});
// kNone's name is empty: no reason.
template <>
inline constexpr auto kEnumNames<Reason> = namesThrough<Reason::kActionStopped>(
    {"", "TOO_CLOSE", "OCCLUDED", "HEAD_MUST_STAY_STILL", "UNKNOWN_OBJECT", "MAX_TIMES", "PURGED",
     "OBJECT_REMOVED", "DUPLICATE_ID", "UNKNOWN_REQUEST", "INTERRUPTED", "CHARACTER_REMOVED",
     "SHUTDOWN", "WORLD_DELETED", "PREEMPTED", "CONVERSATION_ENDED", "ACTION_ENDED",
     "ACTION_STOPPED"});
template <>
inline constexpr auto kEnumNames<StatusCode> = namesThrough<StatusCode::kExhausted>(
    {"OK", "INVALID", "NOT_FOUND", "ALREADY_EXISTS", "EXHAUSTED"});
// R17 Peripheral controllers, R34 Reactive actions (react).
template <>
inline constexpr auto kEnumNames<ControllerKind> =
    namesThrough<ControllerKind::kReact>({"interest", "moving", "path", "tag", "react"});
// R33 Action templates: what a period's request does.
template <>
inline constexpr auto kEnumNames<ActionRequest::Kind> =
    namesThrough<ActionRequest::Kind::kPurge>({"immediate", "monitor", "purge"});

/// The canonical name of `value` (a lookup by index); `fallback` for a value outside E.
template <typename E>
constexpr std::string_view enumName(E value, std::string_view fallback = "?") {
  static_assert(!kEnumNames<E>.empty(), "this enum has no names");
  const auto index = static_cast<std::size_t>(value);
  return index < kEnumNames<E>.size() ? kEnumNames<E>[index] : fallback;
}

/// The value whose canonical name is `name` (exactly), or empty.
template <typename E>
constexpr std::optional<E> enumNamed(std::string_view name) {
  static_assert(!kEnumNames<E>.empty(), "this enum has no names");
  for (std::size_t i = 0; i < kEnumNames<E>.size(); ++i) {
    if (kEnumNames<E>[i] == name) return static_cast<E>(i);
  }
  return std::nullopt;
}

}  // namespace gazecast
