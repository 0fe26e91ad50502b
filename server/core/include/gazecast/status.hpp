#pragma once
/// The answer of the core to a command: a code a caller can act on, and a message that says
/// what and where ("character 'ann': ipd_m must be in [0, 0.2]"). The world is unchanged
/// whenever the code is not kOk.

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

namespace gazecast {

enum class StatusCode : std::uint8_t {
  kOk,
  kInvalid,        ///< malformed: a bad id, a NaN, a number out of range, a missing choice
  kNotFound,       ///< names a character (or controller) that is not there
  kAlreadyExists,  ///< adds what is already there
  kExhausted,      ///< would pass one of the world's limits (WorldLimits)
};

std::string_view toString(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status invalid(std::string message) { return {StatusCode::kInvalid, std::move(message)}; }
  static Status notFound(std::string message) {
    return {StatusCode::kNotFound, std::move(message)};
  }
  static Status alreadyExists(std::string message) {
    return {StatusCode::kAlreadyExists, std::move(message)};
  }
  static Status exhausted(std::string message) {
    return {StatusCode::kExhausted, std::move(message)};
  }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  /// The same status with `where` in front of its message ("bodies[2]: " + message).
  Status prefixed(std::string_view where) const {
    return ok() ? *this : Status(code_, std::string(where) + message_);
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

}  // namespace gazecast
