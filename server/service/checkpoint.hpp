#pragma once
// Checkpoints: a hosted world as one file (what the host knows, id, token, clock, and the
// core's World::save bytes), written atomically (a temporary file, fsync, rename, fsync of
// the directory) and read back checked (magic, version, checksum). They let worlds survive
// a restart (--checkpoint-dir) and move between replicas (ExportWorld / ImportWorld).

#include "world_host.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace gazecast::service {

struct Checkpoint {
  std::string world_id;
  std::string token;
  ClockMode clock = ClockMode::kRealtime;
  std::string world;  ///< World::save() bytes
};

std::string encodeCheckpoint(const Checkpoint& checkpoint);
/// The checkpoint, or why the bytes are not one (another format, truncated, a checksum).
std::variant<Checkpoint, std::string> decodeCheckpoint(std::string_view bytes);

/// The file of a world in a checkpoint directory: DIR/WORLD_ID.gzcw (world ids are plain).
std::filesystem::path checkpointPath(const std::filesystem::path& dir, const std::string& world_id);
/// Writes `bytes` to `path` so that a crash leaves the old file or the new, never a mix.
std::optional<std::string> writeAtomically(const std::filesystem::path& path,
                                           std::string_view bytes);
/// Every *.gzcw file of `dir`, by name, with its bytes or why it could not be read.
std::vector<std::pair<std::filesystem::path, std::variant<std::string, std::string>>>
readCheckpointFiles(const std::filesystem::path& dir);

}  // namespace gazecast::service
