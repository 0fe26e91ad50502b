#include "gazecast/types.hpp"
#include "gazecast/status.hpp"

#include <algorithm>
#include <cctype>

namespace gazecast {

bool isId(std::string_view id) {
  return !id.empty() && id.size() <= kMaxIdBytes && std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 ||
           kIdPunctuation.find(c) != std::string_view::npos;
  });
}

std::string_view toString(Source s) {
  switch (s) {
    case Source::kImmediate:
      return "immediate";
    case Source::kMonitor:
      return "monitor";
    case Source::kUndirected:
      return "undirected";
    case Source::kPeripheral:
      return "peripheral";
  }
  return "?";
}

std::string_view toString(LookClass c) { return c == LookClass::kGlance ? "glance" : "gaze"; }

std::string_view toString(Phase p) { return p == Phase::kShifting ? "shifting" : "fixating"; }

std::string_view toString(TargetKind k) {
  switch (k) {
    case TargetKind::kObject:
      return "object";
    case TargetKind::kLocation:
      return "location";
    case TargetKind::kLocal:
      return "local";
    case TargetKind::kCharacter:
      return "character";
  }
  return "?";
}

std::string_view toString(CharacterPart p) {
  switch (p) {
    case CharacterPart::kEyes:
      return "eyes";
    case CharacterPart::kHead:
      return "head";
    case CharacterPart::kBody:
      return "body";
  }
  return "?";
}

std::string_view toString(Glance g) {
  switch (g) {
    case Glance::kDontCare:
      return "DONT_CARE";
    case Glance::kGlance:
      return "GLANCE";
    case Glance::kGaze:
      return "GAZE";
  }
  return "?";
}

std::string_view toString(EventKind k) {
  switch (k) {
    case EventKind::kAccepted:
      return "ACCEPTED";
    case EventKind::kLockBusy:
      return "LOCK_BUSY";
    case EventKind::kRejected:
      return "REJECTED";
    case EventKind::kStarted:
      return "STARTED";
    case EventKind::kArrived:
      return "ARRIVED";
    case EventKind::kEnded:
      return "ENDED";
    case EventKind::kSkipped:
      return "SKIPPED";
    case EventKind::kMonitorRemoved:
      return "MONITOR_REMOVED";
    case EventKind::kCancelled:
      return "CANCELLED";
    case EventKind::kActionStarted:
      return "ACTION_STARTED";
    case EventKind::kPeriodStarted:
      return "PERIOD_STARTED";
    case EventKind::kActionEnded:
      return "ACTION_ENDED";
    case EventKind::kActionCancelled:
      return "ACTION_CANCELLED";
  }
  return "?";
}

std::string_view toString(Reason r) {
  switch (r) {
    case Reason::kNone:
      return "";
    case Reason::kTooClose:
      return "TOO_CLOSE";
    case Reason::kOccluded:
      return "OCCLUDED";
    case Reason::kHeadMustStayStill:
      return "HEAD_MUST_STAY_STILL";
    case Reason::kUnknownObject:
      return "UNKNOWN_OBJECT";
    case Reason::kMaxTimes:
      return "MAX_TIMES";
    case Reason::kPurged:
      return "PURGED";
    case Reason::kObjectRemoved:
      return "OBJECT_REMOVED";
    case Reason::kDuplicateId:
      return "DUPLICATE_ID";
    case Reason::kUnknownRequest:
      return "UNKNOWN_REQUEST";
    case Reason::kInterrupted:
      return "INTERRUPTED";
    case Reason::kCharacterRemoved:
      return "CHARACTER_REMOVED";
    case Reason::kShutdown:
      return "SHUTDOWN";
    case Reason::kPreempted:
      return "PREEMPTED";
    case Reason::kConversationEnded:
      return "CONVERSATION_ENDED";
    case Reason::kActionEnded:
      return "ACTION_ENDED";
    case Reason::kActionStopped:
      return "ACTION_STOPPED";
    case Reason::kWorldDeleted:
      return "WORLD_DELETED";
  }
  return "?";
}

std::string_view toString(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "OK";
    case StatusCode::kInvalid:
      return "INVALID";
    case StatusCode::kNotFound:
      return "NOT_FOUND";
    case StatusCode::kAlreadyExists:
      return "ALREADY_EXISTS";
    case StatusCode::kExhausted:
      return "EXHAUSTED";
  }
  return "UNKNOWN";
}

}  // namespace gazecast
