#pragma once
// WorldRegistry: the worlds a server holds, by id. It creates them (a strand, a host and a
// fan-out each), finds and authorizes them for a call, lists the ones a token opens,
// deletes them, and closes them all at shutdown; it also counts the calls still open.

#include "auth.hpp"
#include "open_calls.hpp"
#include "thread_annotations.hpp"
#include "tick_fanout.hpp"
#include "world_host.hpp"

#include <boost/asio/io_context.hpp>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace gazecast::service {

/// Where worlds are checkpointed (empty: nowhere), and how often.
struct CheckpointOptions {
  std::string dir;
  double interval_s = 1.0;
};

struct HostLimits {
  std::size_t max_characters = 10000;
  std::size_t max_objects = 100000;
  std::size_t max_watchers = 1000;
  double max_requests_per_s = 20000;  ///< calls on the world per second (a 1 s burst); 0: no limit
};

/// A world as the service holds it: its host (core world, strand, clock) and its watchers.
struct HostedWorld {
  std::shared_ptr<WorldHost> host;
  std::shared_ptr<TickFanout> fanout;
};

class WorldRegistry {
 public:
  WorldRegistry(boost::asio::io_context& io, std::size_t max_worlds, HostLimits limits,
                std::shared_ptr<Metrics> metrics, AdminToken admin,
                CheckpointOptions checkpoints = {}, std::shared_ptr<TaskRunner> runner = {});

  /// A new world, started; or why not (a bad id or tick rate, a taken id, the limit).
  /// `restored`: the world comes back from a checkpoint (its seed and rate are its own).
  std::variant<HostedWorld, grpc::Status> create(const std::string& id, std::uint64_t seed,
                                                 double tick_hz, ClockMode clock,
                                                 const std::string& token,
                                                 std::optional<World> restored = {})
      GAZECAST_EXCLUDES(mutex_);
  /// A world from checkpoint bytes (ImportWorld, a restart), with its id and token; or why
  /// not (INVALID_ARGUMENT naming what is wrong with the bytes, ALREADY_EXISTS, limits).
  std::variant<HostedWorld, grpc::Status> adopt(std::string_view checkpoint);
  /// Every world of the checkpoint directory, started; a line per file for the log: the
  /// world restored, or why the file was refused (the others still restore).
  std::vector<std::string> restoreAll();
  std::optional<HostedWorld> find(const std::string& id) const GAZECAST_EXCLUDES(mutex_);
  /// The world a call names, if its metadata routes to it and its token opens it; else
  /// the status to answer with.
  std::variant<HostedWorld, grpc::Status> authorize(const grpc::CallbackServerContext* context,
                                                    const std::string& world_id) const;
  /// The worlds the call's token opens (all of them for the admin token), by id.
  std::vector<HostedWorld> openedBy(const grpc::CallbackServerContext* context) const
      GAZECAST_EXCLUDES(mutex_);
  void erase(const std::string& id) GAZECAST_EXCLUDES(mutex_);
  /// Closes every world on its strand (CANCELLED for every live request, a status for every
  /// watcher), then ends the client streams; blocks until done. With a checkpoint
  /// directory the worlds are suspended instead (a last checkpoint, nothing cancelled).
  void closeAll() GAZECAST_EXCLUDES(mutex_);

  const AdminToken& admin() const { return admin_; }
  OpenCalls& openCalls() { return open_calls_; }
  ClientStreams& clientStreams() { return client_streams_; }

 private:
  boost::asio::io_context& io_;
  const std::size_t max_worlds_;
  const HostLimits limits_;
  const std::shared_ptr<Metrics> metrics_;
  const AdminToken admin_;
  const CheckpointOptions checkpoints_;
  const std::shared_ptr<TaskRunner> runner_;  // lent to every world it creates
  mutable Mutex mutex_;
  std::map<std::string, HostedWorld> worlds_ GAZECAST_GUARDED_BY(mutex_);
  OpenCalls open_calls_;
  ClientStreams client_streams_;
};

}  // namespace gazecast::service
