// TLS and client-certificate verification with certificates made by the openssl tool at run
// time (self-signed, for 127.0.0.1), against a real server on loopback.
#include <gtest/gtest.h>

#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "ella/client/memory_client.h"
#include "ella/server/memory_server.h"
#include "temp_dir.h"

namespace ella::server {
namespace {

using ::ella::testing::TempDir;

/// A self-signed certificate and key for 127.0.0.1 and localhost; false when openssl fails.
bool MakeCertificate(const std::string& cert, const std::string& key, const std::string& name) {
  const std::string command =
      absl::StrCat("openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=", name,
                   " -addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout ", key, " -out ",
                   cert, " >/dev/null 2>&1");
  return std::system(command.c_str()) == 0;
}

class TlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(MakeCertificate(dir_.Sub("server.pem"), dir_.Sub("server.key"), "ella-server"));
    ASSERT_TRUE(MakeCertificate(dir_.Sub("client.pem"), dir_.Sub("client.key"), "ella-client"));
    config_.listen = "127.0.0.1:0";
    config_.engine.data_dir = dir_.Sub("data");
    config_.tls_cert_file = dir_.Sub("server.pem");
    config_.tls_key_file = dir_.Sub("server.key");
  }

  std::unique_ptr<MemoryServer> Start() {
    absl::StatusOr<std::unique_ptr<MemoryServer>> started = MemoryServer::Start(config_);
    EXPECT_TRUE(started.ok()) << started.status();
    return started.ok() ? *std::move(started) : nullptr;
  }

  absl::Status ListWith(const MemoryServer& server, client::ClientConfig c) {
    c.target = server.address();
    c.deadline = std::chrono::seconds(5);
    return client::MemoryClient(c).ListAgents().status();
  }

  TempDir dir_;
  ServerConfig config_;
};

TEST_F(TlsTest, ClientsMustSpeakTlsAndTrustTheServer) {
  std::unique_ptr<MemoryServer> server = Start();
  ASSERT_NE(server, nullptr);
  client::ClientConfig trusted;
  trusted.tls = true;
  trusted.tls_ca_file = dir_.Sub("server.pem");
  EXPECT_TRUE(ListWith(*server, trusted).ok());

  EXPECT_EQ(ListWith(*server, client::ClientConfig{}).code(), absl::StatusCode::kUnavailable);
  client::ClientConfig wrong_ca = trusted;
  wrong_ca.tls_ca_file = dir_.Sub("client.pem");
  EXPECT_EQ(ListWith(*server, wrong_ca).code(), absl::StatusCode::kUnavailable);
  client::ClientConfig missing_ca = trusted;
  missing_ca.tls_ca_file = dir_.Sub("nothing.pem");
  const absl::Status unreadable = ListWith(*server, missing_ca);
  EXPECT_EQ(unreadable.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(unreadable.message().find("tls_ca_file"), std::string::npos);
}

TEST_F(TlsTest, ClientCertificatesAreVerifiedWhenAsked) {
  config_.tls_client_ca_file = dir_.Sub("client.pem");  // self-signed: its own CA
  std::unique_ptr<MemoryServer> server = Start();
  ASSERT_NE(server, nullptr);
  client::ClientConfig c;
  c.tls = true;
  c.tls_ca_file = dir_.Sub("server.pem");
  EXPECT_FALSE(ListWith(*server, c).ok()) << "no client certificate";
  client::ClientConfig stranger = c;  // a certificate the server's CA did not sign
  stranger.tls_client_cert_file = dir_.Sub("server.pem");
  stranger.tls_client_key_file = dir_.Sub("server.key");
  EXPECT_FALSE(ListWith(*server, stranger).ok());
  c.tls_client_cert_file = dir_.Sub("client.pem");
  c.tls_client_key_file = dir_.Sub("client.key");
  EXPECT_TRUE(ListWith(*server, c).ok());
}

TEST_F(TlsTest, IncompleteTlsSettingsAreRefusedAtStart) {
  config_.tls_key_file.clear();
  EXPECT_EQ(MemoryServer::Start(config_).status().code(), absl::StatusCode::kInvalidArgument);
  config_.tls_cert_file.clear();
  config_.tls_client_ca_file = dir_.Sub("client.pem");
  EXPECT_EQ(MemoryServer::Start(config_).status().code(), absl::StatusCode::kInvalidArgument);
  config_.tls_client_ca_file.clear();
  config_.tls_cert_file = dir_.Sub("missing.pem");
  config_.tls_key_file = dir_.Sub("server.key");
  EXPECT_EQ(MemoryServer::Start(config_).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace ella::server
