#pragma once
// grpc.reflection.v1 beside the v1alpha that gRPC 1.51's reflection library serves, so
// tools that speak only the newer version (current grpcurl, Postman, Kreya) can call us.
// It answers from the process's generated descriptor pool, like the library's v1alpha.

#include "grpc/reflection/v1/reflection.grpc.pb.h"

#include <string>
#include <vector>

namespace gazecast::service {

class ReflectionV1 final : public grpc::reflection::v1::ServerReflection::CallbackService {
 public:
  /// `services`: the full names ListServices answers with.
  explicit ReflectionV1(std::vector<std::string> services) : services_(std::move(services)) {}

  grpc::ServerBidiReactor<grpc::reflection::v1::ServerReflectionRequest,
                          grpc::reflection::v1::ServerReflectionResponse>*
  ServerReflectionInfo(grpc::CallbackServerContext* context) override;

  /// The answer to one request (files are sent with the dependencies not yet sent on
  /// this stream, whose names `sent` keeps).
  grpc::reflection::v1::ServerReflectionResponse answer(
      const grpc::reflection::v1::ServerReflectionRequest& request,
      std::vector<std::string>& sent) const;

 private:
  std::vector<std::string> services_;
};

}  // namespace gazecast::service
