#include "reflection_v1.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

#include <algorithm>

namespace gazecast::service {
namespace {

namespace rv1 = grpc::reflection::v1;
using google::protobuf::DescriptorPool;
using google::protobuf::FileDescriptor;

// The file and every dependency not yet sent on this stream, dependencies first.
void addFile(const FileDescriptor* file, std::vector<std::string>& sent,
             rv1::FileDescriptorResponse* out) {
  if (std::find(sent.begin(), sent.end(), file->name()) != sent.end()) return;
  sent.push_back(file->name());
  for (int i = 0; i < file->dependency_count(); ++i) addFile(file->dependency(i), sent, out);
  google::protobuf::FileDescriptorProto proto;
  file->CopyTo(&proto);
  out->add_file_descriptor_proto(proto.SerializeAsString());
}

// One stream: read a request, write its answer, read the next; one write in flight.
class Stream final
    : public grpc::ServerBidiReactor<rv1::ServerReflectionRequest, rv1::ServerReflectionResponse> {
 public:
  explicit Stream(const ReflectionV1& service) : service_(service) { StartRead(&request_); }
  void OnReadDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status::OK);
      return;
    }
    response_ = service_.answer(request_, sent_);
    StartWrite(&response_);
  }
  void OnWriteDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status::CANCELLED);
      return;
    }
    StartRead(&request_);
  }
  void OnDone() override { delete this; }

 private:
  const ReflectionV1& service_;
  rv1::ServerReflectionRequest request_;
  rv1::ServerReflectionResponse response_;
  std::vector<std::string> sent_;
};

}  // namespace

grpc::ServerBidiReactor<rv1::ServerReflectionRequest, rv1::ServerReflectionResponse>*
ReflectionV1::ServerReflectionInfo(grpc::CallbackServerContext*) {
  return new Stream(*this);
}

rv1::ServerReflectionResponse ReflectionV1::answer(const rv1::ServerReflectionRequest& request,
                                                   std::vector<std::string>& sent) const {
  rv1::ServerReflectionResponse out;
  out.set_valid_host(request.host());
  *out.mutable_original_request() = request;
  const DescriptorPool* pool = DescriptorPool::generated_pool();
  const auto notFound = [&](const std::string& what) {
    out.mutable_error_response()->set_error_code(static_cast<int>(grpc::StatusCode::NOT_FOUND));
    out.mutable_error_response()->set_error_message(what + " not found");
  };
  switch (request.message_request_case()) {
    case rv1::ServerReflectionRequest::kListServices:
      for (const auto& name : services_)
        out.mutable_list_services_response()->add_service()->set_name(name);
      break;
    case rv1::ServerReflectionRequest::kFileByFilename:
      if (const FileDescriptor* f = pool->FindFileByName(request.file_by_filename())) {
        addFile(f, sent, out.mutable_file_descriptor_response());
      } else {
        notFound("file '" + request.file_by_filename() + "'");
      }
      break;
    case rv1::ServerReflectionRequest::kFileContainingSymbol:
      if (const FileDescriptor* f =
              pool->FindFileContainingSymbol(request.file_containing_symbol())) {
        addFile(f, sent, out.mutable_file_descriptor_response());
      } else {
        notFound("symbol '" + request.file_containing_symbol() + "'");
      }
      break;
    case rv1::ServerReflectionRequest::kFileContainingExtension: {
      const auto& e = request.file_containing_extension();
      const auto* type = pool->FindMessageTypeByName(e.containing_type());
      const auto* ext = type ? pool->FindExtensionByNumber(type, e.extension_number()) : nullptr;
      if (ext != nullptr) {
        addFile(ext->file(), sent, out.mutable_file_descriptor_response());
      } else {
        notFound("extension " + std::to_string(e.extension_number()) + " of '" +
                 e.containing_type() + "'");
      }
      break;
    }
    case rv1::ServerReflectionRequest::kAllExtensionNumbersOfType: {
      const auto* type = pool->FindMessageTypeByName(request.all_extension_numbers_of_type());
      if (type == nullptr) {
        notFound("type '" + request.all_extension_numbers_of_type() + "'");
        break;
      }
      std::vector<const google::protobuf::FieldDescriptor*> extensions;
      pool->FindAllExtensions(type, &extensions);
      auto* numbers = out.mutable_all_extension_numbers_response();
      numbers->set_base_type_name(type->full_name());
      for (const auto* x : extensions) numbers->add_extension_number(x->number());
      break;
    }
    case rv1::ServerReflectionRequest::MESSAGE_REQUEST_NOT_SET:
      out.mutable_error_response()->set_error_code(
          static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
      out.mutable_error_response()->set_error_message("the request asks nothing");
      break;
  }
  return out;
}

}  // namespace gazecast::service
