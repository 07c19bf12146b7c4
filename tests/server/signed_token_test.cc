// Signed tokens: servers that share a token signing key (the shards of one deployment) accept
// each other's tokens, refuse forged or foreign ones, and keep revocations across restarts.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "absl/strings/escaping.h"
#include "ella/client/memory_client.h"
#include "ella/memory/storage/records.pb.h"
#include "ella/server/memory_server.h"
#include "temp_dir.h"

namespace ella::server {
namespace {

namespace v1 = ::ella::memory::v1;
using ::ella::testing::TempDir;

constexpr char kKey[] = "a shared key of well over thirty-two bytes, for the test\n";

std::string ReadLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

/// One server with authentication on; `key` empty means no signing key.
struct Server {
  Server(const TempDir& dir, const std::string& name, const std::string& key) {
    config.listen = "127.0.0.1:0";
    config.auth = true;
    config.engine.data_dir = dir.Sub(name);
    config.admin_token_file = dir.Sub(name + "-admin-token");
    if (!key.empty()) {
      config.token_signing_key_file = dir.Sub(name + ".key");
      std::ofstream(config.token_signing_key_file) << key;
      std::filesystem::permissions(
          config.token_signing_key_file,
          std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
    }
    Restart();
  }

  void Restart() {
    server.reset();
    absl::StatusOr<std::unique_ptr<MemoryServer>> started = MemoryServer::Start(config);
    ASSERT_TRUE(started.ok()) << started.status();
    server = *std::move(started);
  }

  std::unique_ptr<client::MemoryClient> With(const std::string& secret) const {
    client::ClientConfig c;
    c.target = server->address();
    c.token = secret;
    return std::make_unique<client::MemoryClient>(c);
  }

  std::string admin_secret() const { return ReadLine(config.admin_token_file); }

  ServerConfig config;
  std::unique_ptr<MemoryServer> server;
};

std::string AgentToken(client::MemoryClient& admin, const std::string& agent) {
  v1::CreateTokenRequest request;
  request.set_role(v1::ROLE_AGENT);
  request.set_name("for " + agent);
  request.add_agent_ids(agent);
  absl::StatusOr<v1::CreateTokenResponse> created = admin.CreateToken(request);
  EXPECT_TRUE(created.ok()) << created.status();
  return created.ok() ? created->secret() : "";
}

void CreateAgent(client::MemoryClient& admin, const std::string& agent) {
  v1::CreateAgentRequest request;
  request.set_agent_id(agent);
  ASSERT_TRUE(admin.CreateAgent(request).ok()) << agent;
}

class SignedTokenTest : public ::testing::Test {
 protected:
  TempDir dir_;
  Server a_{dir_, "a", kKey};
  Server b_{dir_, "b", kKey};
};

TEST_F(SignedTokenTest, ATokenFromOneServerWorksOnEveryServerWithTheKey) {
  // Each server's first admin token is signed: either administers both.
  std::unique_ptr<client::MemoryClient> admin_on_b = b_.With(a_.admin_secret());
  CreateAgent(*admin_on_b, "alice");
  CreateAgent(*admin_on_b, "bob");
  EXPECT_TRUE(a_.With(b_.admin_secret())->ListAgents().ok());

  const std::string alice = AgentToken(*a_.With(a_.admin_secret()), "alice");
  ASSERT_EQ(alice.rfind("ellas_", 0), 0u) << alice;
  EXPECT_TRUE(b_.With(alice)->GetAgent("alice").ok());
  EXPECT_EQ(b_.With(alice)->GetAgent("bob").status().code(), absl::StatusCode::kPermissionDenied);
  // The issuing server lists it; the other does not know of it.
  EXPECT_EQ(a_.With(a_.admin_secret())->ListTokens()->size(), 2u);
  EXPECT_EQ(b_.With(b_.admin_secret())->ListTokens()->size(), 1u);
}

TEST_F(SignedTokenTest, ForgedTamperedAndForeignTokensAreRefused) {
  CreateAgent(*a_.With(a_.admin_secret()), "alice");
  const std::string alice = AgentToken(*a_.With(a_.admin_secret()), "alice");
  // Rewrite the carried record as an admin token, keeping the signature.
  const size_t dot = alice.find('.');
  std::string payload;
  ASSERT_TRUE(absl::WebSafeBase64Unescape(alice.substr(6, dot - 6), &payload));
  ella::memory::storage::AccessTokenRecord record;
  ASSERT_TRUE(record.ParseFromString(payload));
  record.set_role(3);
  record.clear_agent_ids();
  const std::string forged =
      "ellas_" + absl::WebSafeBase64Escape(record.SerializeAsString()) + alice.substr(dot);
  absl::Status status = a_.With(forged)->ListAgents().status();
  EXPECT_EQ(status.code(), absl::StatusCode::kUnauthenticated);
  EXPECT_NE(status.message().find("signature"), std::string::npos) << status;
  EXPECT_EQ(a_.With("ellas_garbage")->ListAgents().status().code(),
            absl::StatusCode::kUnauthenticated);

  Server other(dir_, "other", "another deployment's key, also long enough to be accepted");
  status = other.With(alice)->GetAgent("alice").status();
  EXPECT_EQ(status.code(), absl::StatusCode::kUnauthenticated);
  EXPECT_NE(status.message().find("signature"), std::string::npos) << status;

  Server plain(dir_, "plain", "");
  status = plain.With(alice)->GetAgent("alice").status();
  EXPECT_EQ(status.code(), absl::StatusCode::kUnauthenticated);
  EXPECT_NE(status.message().find("token_signing_key_file"), std::string::npos) << status;
  EXPECT_EQ(plain.admin_secret().rfind("ella_", 0), 0u) << "no key: plain tokens as before";
}

TEST_F(SignedTokenTest, ARevocationRecordedOnEveryServerStopsTheTokenForGood) {
  CreateAgent(*a_.With(a_.admin_secret()), "alice");
  CreateAgent(*b_.With(b_.admin_secret()), "alice");
  std::unique_ptr<client::MemoryClient> admin_a = a_.With(a_.admin_secret());
  std::unique_ptr<client::MemoryClient> admin_b = b_.With(b_.admin_secret());
  v1::CreateTokenRequest create;
  create.set_role(v1::ROLE_AGENT);
  create.add_agent_ids("alice");
  absl::StatusOr<v1::CreateTokenResponse> token = admin_a->CreateToken(create);
  ASSERT_TRUE(token.ok());
  const std::string id = token->token().token_id();

  v1::RevokeTokenRequest revoke;
  revoke.set_token_id(id);
  absl::StatusOr<v1::RevokeTokenResponse> on_a = admin_a->RevokeToken(revoke);
  ASSERT_TRUE(on_a.ok()) << on_a.status();
  EXPECT_TRUE(on_a->known());
  EXPECT_EQ(a_.With(token->secret())->GetAgent("alice").status().code(),
            absl::StatusCode::kUnauthenticated);
  // Until b records it too, b still accepts the token: the fan-out revokes on every shard.
  EXPECT_TRUE(b_.With(token->secret())->GetAgent("alice").ok());
  EXPECT_EQ(admin_b->RevokeToken(revoke).status().code(), absl::StatusCode::kNotFound);
  revoke.set_even_if_unknown(true);
  absl::StatusOr<v1::RevokeTokenResponse> on_b = admin_b->RevokeToken(revoke);
  ASSERT_TRUE(on_b.ok()) << on_b.status();
  EXPECT_FALSE(on_b->known());
  EXPECT_EQ(b_.With(token->secret())->GetAgent("alice").status().code(),
            absl::StatusCode::kUnauthenticated);

  admin_b.reset();
  b_.Restart();
  EXPECT_EQ(b_.With(token->secret())->GetAgent("alice").status().code(),
            absl::StatusCode::kUnauthenticated);
  absl::StatusOr<v1::ListTokensResponse> listed =
      b_.With(b_.admin_secret())->ListTokens(v1::ListTokensRequest());
  ASSERT_TRUE(listed.ok());
  ASSERT_EQ(listed->revoked_token_ids_size(), 1);
  EXPECT_EQ(listed->revoked_token_ids(0), id);

  revoke.set_token_id("tok_not-an-id");
  EXPECT_EQ(admin_a->RevokeToken(revoke).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(SignedTokenConfigTest, AShortKeyOrOversizedTokenIsRefusedByName) {
  TempDir dir;
  ServerConfig config;
  config.listen = "127.0.0.1:0";
  config.auth = true;
  config.engine.data_dir = dir.Sub("data");
  config.admin_token_file = dir.Sub("admin-token");
  config.token_signing_key_file = dir.Sub("key");
  std::ofstream(config.token_signing_key_file) << "too short\n";
  absl::StatusOr<std::unique_ptr<MemoryServer>> started = MemoryServer::Start(config);
  EXPECT_EQ(started.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(started.status().message().find("token_signing_key"), std::string::npos)
      << started.status();
  config.token_signing_key_file = dir.Sub("missing");
  EXPECT_EQ(MemoryServer::Start(config).status().code(), absl::StatusCode::kInvalidArgument);

  Server server(dir, "s", kKey);
  v1::CreateTokenRequest request;
  request.set_role(v1::ROLE_OBSERVER);
  for (int i = 0; i < 300; ++i)
    request.add_agent_ids("agent-with-a-long-name-" + std::to_string(i));
  absl::StatusOr<v1::CreateTokenResponse> big =
      server.With(server.admin_secret())->CreateToken(request);
  EXPECT_EQ(big.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(big.status().message().find("agent_ids"), std::string::npos) << big.status();
}

}  // namespace
}  // namespace ella::server
