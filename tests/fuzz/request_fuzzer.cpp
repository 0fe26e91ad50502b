// Every request type's path from raw bytes to a live world, as the service takes it: the
// first byte picks the request type (request_paths.hpp), the rest are the message's bytes,
// parsed by the service's own parseMessage, converted (convert.cpp) and applied to a small
// live world, which then steps. ImportWorld's bytes go through decodeCheckpoint and
// World::restore; "restore" wraps the bytes as a saved world's payload with a valid header
// and checksum, so that restore's reading of the state itself is fuzzed, not only the
// checksum. Requests that never reach the core (CreateWorld, GetWorld, Step, Watch, ...)
// are parsed.

#include "request_paths.hpp"

#include <google/protobuf/stubs/logging.h>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  static grpc::internal::GrpcLibraryInitializer init;  // ByteBuffer and Slice need gRPC
  init.summon();
  // protobuf logs every string that is not UTF-8; the fuzzer makes millions.
  google::protobuf::SetLogHandler(
      [](google::protobuf::LogLevel, const char*, int, const std::string&) {});
  (void)gazecast::fuzz::baseWorld();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const auto& paths = gazecast::fuzz::requestPaths();
  paths[data[0] % paths.size()].run(std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  return 0;
}
