#include "auth.hpp"

#include <random>

namespace gazecast::service {

std::string newToken() {
  std::random_device entropy;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (int i = 0; i < 32; ++i) token += kHex[entropy() % 16];
  return token;
}

bool sameToken(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

std::optional<std::string> bearerToken(const grpc::CallbackServerContext* context) {
  const auto& metadata = context->client_metadata();
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) return std::nullopt;
  const std::string value(it->second.data(), it->second.size());
  constexpr std::string_view kBearer = "Bearer ";
  if (value.rfind(kBearer, 0) != 0) return std::string{};
  return value.substr(kBearer.size());
}

std::string routedWorld(const grpc::CallbackServerContext* context) {
  const auto& metadata = context->client_metadata();
  const auto it = metadata.find(kRoutingKey);
  return it == metadata.end() ? std::string() : std::string(it->second.data(), it->second.size());
}

std::optional<grpc::Status> misrouted(const grpc::CallbackServerContext* context,
                                      const std::string& world_id) {
  const std::string routed = routedWorld(context);
  if (routed.empty() || routed == world_id) return std::nullopt;
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                      std::string(kRoutingKey) + " metadata '" + routed +
                          "' names another world than world_id '" + world_id + "'");
}

bool AdminToken::carriedBy(const grpc::CallbackServerContext* context) const {
  const auto token = bearerToken(context);
  return !token_.empty() && token && sameToken(*token, token_);
}

}  // namespace gazecast::service
