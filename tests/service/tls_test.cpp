// TLS: the server serves over TLS with the certificate it is given.

#include "service_fixture.hpp"

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <thread>

namespace gazecast {
namespace {

namespace pb = ::gazecast::v1;
using grpc::StatusCode;
using testing::ServiceTest;
using testing::sphere;

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// TLS: with a certificate and key the server speaks only TLS; a client trusting the
// certificate gets through, a plaintext client does not.
TEST(ServiceTlsTest, ServesOverTlsWithTheGivenCertificate) {
  const std::string dir = ::testing::TempDir() + "gazecast-tls-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string cert = dir + "/cert.pem", key = dir + "/key.pem";
  const std::string command =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost "
      "-addext subjectAltName=DNS:localhost -keyout " +
      key + " -out " + cert + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << "openssl could not make a test certificate";
  service::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.tls_cert_file = cert;
  options.tls_key_file = key;
  service::Server server(options);
  ASSERT_FALSE(server.start());
  // An address, not a name: no resolver runs (c-ares leaks a little under LeakSanitizer);
  // the certificate's name is checked through the target-name override.
  const std::string target = "127.0.0.1:" + std::to_string(server.port());
  grpc::ChannelArguments names;
  names.SetSslTargetNameOverride("localhost");

  grpc::SslCredentialsOptions trust;
  trust.pem_root_certs = readAll(cert);
  auto secure =
      pb::Gazecast::NewStub(grpc::CreateCustomChannel(target, grpc::SslCredentials(trust), names));
  pb::CreateWorldRequest create;
  create.set_world_id("tls");
  pb::CreateWorldResponse created;
  grpc::ClientContext secure_context;
  secure_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  EXPECT_TRUE(secure->CreateWorld(&secure_context, create, &created).ok());

  auto plain =
      pb::Gazecast::NewStub(grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
  grpc::ClientContext plain_context;
  plain_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(3));
  create.set_world_id("plain");
  EXPECT_FALSE(plain->CreateWorld(&plain_context, create, &created).ok());
  server.shutdown();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gazecast
