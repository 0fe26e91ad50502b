#include "checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace gazecast::service {
namespace {

constexpr char kMagic[4] = {'G', 'Z', 'C', 'K'};
constexpr std::uint32_t kVersion = 1;

template <typename T>
void put(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}
void putText(std::string& out, std::string_view text) {
  put(out, static_cast<std::uint64_t>(text.size()));
  out += text;
}

// Reads from the front of `in`; false once it runs short.
template <typename T>
bool take(std::string_view& in, T& value) {
  if (in.size() < sizeof value) return false;
  std::memcpy(&value, in.data(), sizeof value);
  in.remove_prefix(sizeof value);
  return true;
}
bool takeText(std::string_view& in, std::string& text) {
  std::uint64_t size = 0;
  if (!take(in, size) || size > in.size()) return false;
  text.assign(in.data(), static_cast<std::size_t>(size));
  in.remove_prefix(static_cast<std::size_t>(size));
  return true;
}

std::string errnoText(const std::string& what, const std::filesystem::path& path) {
  return what + " '" + path.string() + "': " + std::strerror(errno);
}

}  // namespace

std::string encodeCheckpoint(const Checkpoint& c) {
  std::string body;
  putText(body, c.world_id);
  putText(body, c.token);
  put(body, static_cast<std::uint8_t>(c.clock));
  putText(body, c.world);
  std::string out(kMagic, sizeof kMagic);
  put(out, kVersion);
  out += body;
  put(out, checksum64(body));
  return out;
}

std::variant<Checkpoint, std::string> decodeCheckpoint(std::string_view bytes) {
  if (bytes.size() < sizeof kMagic + sizeof kVersion + sizeof(std::uint64_t) ||
      bytes.substr(0, sizeof kMagic) != std::string_view(kMagic, sizeof kMagic)) {
    return std::string("not a gazecast checkpoint");
  }
  std::string_view in = bytes.substr(sizeof kMagic);
  std::uint32_t version = 0;
  take(in, version);
  if (version != kVersion) {
    return "checkpoint format " + std::to_string(version) + ", this build reads " +
           std::to_string(kVersion);
  }
  const std::string_view body = in.substr(0, in.size() - sizeof(std::uint64_t));
  std::uint64_t checksum = 0;
  std::memcpy(&checksum, in.data() + body.size(), sizeof checksum);
  if (checksum != checksum64(body)) return std::string("checkpoint fails its checksum");
  Checkpoint c;
  std::uint8_t clock = 0;
  std::string_view fields = body;
  if (!takeText(fields, c.world_id) || !takeText(fields, c.token) || !take(fields, clock) ||
      !takeText(fields, c.world) || !fields.empty() || clock > 1) {
    return std::string("checkpoint is corrupt");
  }
  c.clock = clock == 0 ? ClockMode::kRealtime : ClockMode::kStepped;
  return c;
}

std::filesystem::path checkpointPath(const std::filesystem::path& dir,
                                     const std::string& world_id) {
  return dir / (world_id + ".gzcw");
}

std::optional<std::string> writeAtomically(const std::filesystem::path& path,
                                           std::string_view bytes) {
  const std::filesystem::path temporary = path.string() + ".tmp";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return errnoText("cannot create", temporary);
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string error = errnoText("cannot write", temporary);
      ::close(fd);
      return error;
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) return errnoText("cannot flush", temporary);
  if (::rename(temporary.c_str(), path.c_str()) != 0) return errnoText("cannot rename", temporary);
  // The rename itself reaches the disk with the directory.
  const int dir = ::open(path.parent_path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return std::nullopt;
}

std::vector<std::pair<std::filesystem::path, std::variant<std::string, std::string>>>
readCheckpointFiles(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> paths;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    if (entry.path().extension() == ".gzcw") paths.push_back(entry.path());
  }
  std::sort(paths.begin(), paths.end());
  std::vector<std::pair<std::filesystem::path, std::variant<std::string, std::string>>> out;
  for (const auto& path : paths) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    if (!in.good() && !in.eof()) {
      out.emplace_back(path, std::variant<std::string, std::string>(
                                 std::in_place_index<1>, "cannot read '" + path.string() + "'"));
    } else {
      out.emplace_back(path,
                       std::variant<std::string, std::string>(std::in_place_index<0>, bytes.str()));
    }
  }
  return out;
}

}  // namespace gazecast::service
