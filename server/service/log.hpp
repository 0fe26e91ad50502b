#pragma once
// Structured logs of the server: one JSON object per line on standard error, through
// spdlog. Fields are given as (name, value) pairs; values are escaped here.

#include <spdlog/spdlog.h>

#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

namespace gazecast::service::log {

/// Sets up the JSON-lines logger at `level` ("trace", "debug", "info", "warn", "error",
/// "off"); false for an unknown level.
bool configure(std::string_view level);

using Field = std::pair<std::string_view, std::string>;

/// {"ts":...,"level":...,"msg":MESSAGE,"name":"value",...}
void write(spdlog::level::level_enum level, std::string_view message,
           std::initializer_list<Field> fields = {});

inline void info(std::string_view message, std::initializer_list<Field> fields = {}) {
  write(spdlog::level::info, message, fields);
}
inline void warn(std::string_view message, std::initializer_list<Field> fields = {}) {
  write(spdlog::level::warn, message, fields);
}

}  // namespace gazecast::service::log
