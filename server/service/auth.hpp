#pragma once
// Who may call what: bearer tokens (a world's own, or the admin token) and the routing key
// that routers hash on. No world state here; WorldRegistry::authorize combines the two.

#include <grpcpp/server_context.h>

#include <optional>
#include <string>

namespace gazecast::service {

/// Metadata naming the world a call is for. Routers hash on it; StreamSnapshots needs it;
/// on any other call it must agree with the request's world_id.
inline constexpr char kRoutingKey[] = "x-gazecast-world";

/// A fresh world access token: 32 hex digits from the system's entropy source.
std::string newToken();

/// `authorization: Bearer TOKEN` metadata: the token, "" when the value is not a bearer
/// token, empty when there is no such metadata.
std::optional<std::string> bearerToken(const grpc::CallbackServerContext* context);

/// Compares without an early exit, so the time taken says nothing about the token.
bool sameToken(const std::string& a, const std::string& b);

/// The routing key's value; empty when absent.
std::string routedWorld(const grpc::CallbackServerContext* context);

/// INVALID_ARGUMENT when the routing key names another world than `world_id` (such a call
/// would reach the wrong replica behind a router).
std::optional<grpc::Status> misrouted(const grpc::CallbackServerContext* context,
                                      const std::string& world_id);

class AdminToken {
 public:
  explicit AdminToken(std::string token) : token_(std::move(token)) {}
  /// True when no admin token is set (anyone may create worlds).
  bool open() const { return token_.empty(); }
  /// True when an admin token is set and the call carries it.
  bool carriedBy(const grpc::CallbackServerContext* context) const;

 private:
  std::string token_;
};

}  // namespace gazecast::service
