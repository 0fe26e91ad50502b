#include "log.hpp"

#include <spdlog/sinks/stdout_sinks.h>

#include <atomic>
#include <cstdio>

namespace gazecast::service::log {
namespace {

// Until configure() is called (as gazecast-server does) nothing is logged: a library used
// by tests or tools stays quiet.
std::atomic<bool> configured{false};

std::string escaped(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  return out;
}

}  // namespace

bool configure(std::string_view level) {
  const auto parsed = spdlog::level::from_str(std::string(level));
  if (parsed == spdlog::level::off && level != "off") return false;
  auto logger = spdlog::stderr_logger_mt("gazecast");
  // The message is the rest of a JSON object: the pattern opens it and closes it.
  logger->set_pattern(R"({"ts":"%Y-%m-%dT%H:%M:%S.%fZ","level":"%l",%v})",
                      spdlog::pattern_time_type::utc);
  logger->set_level(parsed);
  spdlog::set_default_logger(logger);
  configured = true;
  return true;
}

void write(spdlog::level::level_enum level, std::string_view message,
           std::initializer_list<Field> fields) {
  if (!configured || !spdlog::should_log(level)) return;
  std::string body = "\"msg\":\"" + escaped(message) + "\"";
  for (const auto& [name, value] : fields) {
    body += ",\"" + std::string(name) + "\":\"" + escaped(value) + "\"";
  }
  spdlog::log(level, "{}", body);
}

}  // namespace gazecast::service::log
