#pragma once
// The channel and token helper of gazecast::client: a stub that carries the world's token and
// routing key on each call, and names for the streamed enums.

#include "gazecast/v1/service.grpc.pb.h"

#include <grpcpp/grpcpp.h>

#include <cctype>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>

namespace gazecast::client {

namespace pb = gazecast::v1;

// "SOURCE_UNDIRECTED" -> "undirected": a generated enum name without its prefix.
inline std::string shortName(const std::string& name, std::string_view prefix) {
  std::string s = name.substr(prefix.size());
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
inline std::string sourceName(pb::Source s) { return shortName(pb::Source_Name(s), "SOURCE_"); }
inline std::string outcomeName(pb::Outcome o) { return shortName(pb::Outcome_Name(o), "OUTCOME_"); }
inline std::string eventName(pb::EventKind e) {
  return shortName(pb::EventKind_Name(e), "EVENT_KIND_");
}

inline std::string focusName(const pb::Focus& f) {
  switch (f.kind()) {
    case pb::FOCUS_KIND_OBJECT:
      return f.object_id();
    case pb::FOCUS_KIND_LOCATION:
      return "a location";
    case pb::FOCUS_KIND_LOCAL:
      return "a direction";
    case pb::FOCUS_KIND_CHARACTER:  // R26
      return "char " + f.character_id();
    default:
      return "nothing";
  }
}

// A connection to gazecast-server for one world: every call carries its token and its id
// as routing metadata.
class Client {
 public:
  explicit Client(const std::string& address)
      : stub_(pb::Gazecast::NewStub(
            grpc::CreateChannel(address, grpc::InsecureChannelCredentials()))) {}

  pb::Gazecast::Stub& stub() { return *stub_; }
  /// Uses an existing world and its token for the calls that follow.
  void useWorld(std::string world, std::string token) {
    world_ = std::move(world);
    token_ = std::move(token);
  }

  /// A context with the token and a deadline, for one call.
  std::unique_ptr<grpc::ClientContext> context(
      std::chrono::milliseconds timeout = std::chrono::seconds(10)) const {
    auto c = std::make_unique<grpc::ClientContext>();
    if (!token_.empty()) c->AddMetadata("authorization", "Bearer " + token_);
    // The routing key: a router in front of several replicas hashes on it (docker/).
    if (!world_.empty()) c->AddMetadata("x-gazecast-world", world_);
    c->set_deadline(std::chrono::system_clock::now() + timeout);
    return c;
  }

  template <typename Request, typename Response>
  using Method = grpc::Status (pb::Gazecast::Stub::*)(grpc::ClientContext*, const Request&,
                                                      Response*);

  /// Calls a unary RPC and returns its status, for a caller that handles some failures.
  template <typename Request, typename Response>
  grpc::Status tryCall(Method<Request, Response> method, const Request& request,
                       Response* response) {
    return (stub_.get()->*method)(context().get(), request, response);
  }

  /// Calls a unary RPC; throws with the call's name and status when it fails.
  template <typename Request, typename Response>
  Response call(const char* name, Method<Request, Response> method, const Request& request) {
    Response response;
    const grpc::Status status = tryCall(method, request, &response);
    if (!status.ok()) {
      throw std::runtime_error(std::string(name) + ": " + status.error_message() + " (code " +
                               std::to_string(status.error_code()) + ")");
    }
    return response;
  }

  /// Creates a world (with the admin token, if any) and keeps the world's token for the
  /// calls that follow.
  pb::WorldInfo createWorld(const std::string& world, std::uint64_t seed, pb::ClockMode clock,
                            const std::string& admin_token) {
    pb::CreateWorldRequest request;
    request.set_world_id(world);
    request.set_seed(seed);
    request.set_clock(clock);
    world_ = world;
    token_ = admin_token;
    auto response = call("CreateWorld", &pb::Gazecast::Stub::CreateWorld, request);
    token_ = response.access_token();
    return response.world();
  }

 private:
  std::unique_ptr<pb::Gazecast::Stub> stub_;
  std::string world_, token_;
};

inline pb::Vec3 vec(double x, double y, double z) {
  pb::Vec3 v;
  v.set_x(x);
  v.set_y(y);
  v.set_z(z);
  return v;
}

}  // namespace gazecast::client
