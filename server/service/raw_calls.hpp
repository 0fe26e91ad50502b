#pragma once
// The service parses its own requests. gRPC's generated handlers answer bytes that do not
// parse as the request (garbage, invalid UTF-8 in a string field) with UNIMPLEMENTED and an
// empty message; with every method registered raw, such bytes get INVALID_ARGUMENT saying
// which message they failed to be. UnaryCall is the reactor of one unary call: it owns the
// parsed request and the reply message, and serialises the reply when the call finishes OK.

#include <google/protobuf/message.h>
#include <grpcpp/support/byte_buffer.h>
#include <grpcpp/support/server_callback.h>

namespace gazecast::service {

/// Parses `bytes` as `message`: OK, or INVALID_ARGUMENT naming the message type. `where`
/// prefixes the message ("snapshot 3: ").
grpc::Status parseMessage(const grpc::ByteBuffer& bytes, google::protobuf::Message& message,
                          const std::string& where = {});

/// Serialises `message` into `out`.
void serialiseMessage(const google::protobuf::Message& message, grpc::ByteBuffer& out);

class UnaryCall : public grpc::ServerUnaryReactor {
 public:
  grpc::CallbackServerContext* context() const { return context_; }
  /// Finishes the call: with the reply message when `status` is OK, else with `status` alone.
  void finish(const grpc::Status& status);
  void OnDone() override { delete this; }

 protected:
  UnaryCall(grpc::CallbackServerContext* context, grpc::ByteBuffer* reply)
      : context_(context), reply_(reply) {}
  virtual const google::protobuf::Message& replyMessage() const = 0;

 private:
  grpc::CallbackServerContext* const context_;
  grpc::ByteBuffer* const reply_;
};

/// A unary call of one method: `request` (parsed before the handler sees it), `response`.
template <typename Request, typename Response>
class Call final : public UnaryCall {
 public:
  Call(grpc::CallbackServerContext* context, grpc::ByteBuffer* reply) : UnaryCall(context, reply) {}
  Request request;
  Response response;

 private:
  const google::protobuf::Message& replyMessage() const override { return response; }
};

}  // namespace gazecast::service
