#include "raw_calls.hpp"

#include <grpcpp/support/proto_buffer_reader.h>
#include <grpcpp/support/proto_buffer_writer.h>

#include <string>

namespace gazecast::service {

grpc::Status parseMessage(const grpc::ByteBuffer& bytes, google::protobuf::Message& message,
                          const std::string& where) {
  grpc::ByteBuffer readable(bytes);  // shares the slices; the reader needs a mutable buffer
  grpc::ProtoBufferReader reader(&readable);
  if (reader.status().ok() && message.ParseFromZeroCopyStream(&reader)) return grpc::Status::OK;
  return {grpc::StatusCode::INVALID_ARGUMENT,
          where + "the " + std::to_string(bytes.Length()) + " bytes received are not a " +
              message.GetTypeName() +
              " (malformed protobuf wire format, or a string field that is not valid UTF-8)"};
}

void serialiseMessage(const google::protobuf::Message& message, grpc::ByteBuffer& out) {
  out.Clear();
  grpc::ProtoBufferWriter writer(&out, grpc::kProtoBufferWriterMaxBufferLength,
                                 static_cast<int>(message.ByteSizeLong()));
  message.SerializeToZeroCopyStream(&writer);
}

void UnaryCall::finish(const grpc::Status& status) {
  if (status.ok()) serialiseMessage(replyMessage(), *reply_);
  Finish(status);
}

}  // namespace gazecast::service
