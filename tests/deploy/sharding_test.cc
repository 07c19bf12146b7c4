// Sharding by agent behind an off-the-shelf gRPC proxy: three ella-memory-server shards on
// loopback and Debian's nginx routing by a consistent hash of the x-ella-agent header, with the
// configuration the README documents (docker/nginx/ella-shards.conf).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "ella/client/memory_client.h"
#include "ella/client/shard_fanout.h"
#include "ella/server/memory_server.h"
#include "load_runner.h"
#include "temp_dir.h"

extern char** environ;

namespace ella::server {
namespace {

namespace v1 = ::ella::memory::v1;
using ::ella::testing::TempDir;

constexpr int kShards = 3;
constexpr int kAgents = 300;

/// A loopback port nothing listens on now.
int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t size = sizeof(address);
  ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address));
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &size);
  ::close(fd);
  return ntohs(address.sin_port);
}

std::string NginxBinary() {
  if (const char* path = std::getenv("ELLA_NGINX")) return path;
  return "/usr/sbin/nginx";
}

std::string AgentName(int i) {
  std::string name = "agent-" + std::to_string(i);
  if (i % 50 == 7) name += " café";  // bytes outside ASCII travel percent-encoded
  return name;
}

v1::Event EventOf(int i) {
  v1::Event e;
  e.mutable_created_at()->set_seconds(1746090000 + i);
  e.mutable_location()->set_x(i % 100);
  e.mutable_location()->set_y(i % 37);
  e.set_description("met a friend at the bakery #" + std::to_string(i));
  return e;
}

v1::RetrieveRequest QueryOf(const std::string& agent) {
  v1::RetrieveRequest q;
  q.set_agent_id(agent);
  q.mutable_time()->set_seconds(1746093600);
  q.mutable_location()->set_x(10);
  q.mutable_location()->set_y(10);
  q.set_text("bakery");
  q.set_read_only(true);
  return q;
}

std::vector<uint64_t> Ids(const absl::StatusOr<v1::RetrieveResponse>& r) {
  std::vector<uint64_t> ids;
  if (r.ok()) {
    for (const v1::ScoredEvent& s : r->results()) ids.push_back(s.event().event_id());
  }
  return ids;
}

class ShardingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::access(NginxBinary().c_str(), X_OK) != 0) {
      GTEST_SKIP() << NginxBinary() << " is missing (scripts/setup-deps.sh installs nginx-light)";
    }
    for (int s = 0; s < kShards; ++s) StartShard(s, "127.0.0.1:0");
    StartNginx();
  }

  void TearDown() override { StopNginx(); }

  void StopNginx() {
    if (nginx_ > 0) {
      ::kill(nginx_, SIGTERM);
      ::waitpid(nginx_, nullptr, 0);
      nginx_ = 0;
    }
  }

  void StartShard(int s, const std::string& listen) {
    ServerConfig config;
    config.listen = listen;
    config.engine.data_dir = dir_.Sub("shard-" + std::to_string(s));
    if (!signing_key_file_.empty()) {
      config.auth = true;
      config.token_signing_key_file = signing_key_file_;
    }
    absl::StatusOr<std::unique_ptr<MemoryServer>> started = MemoryServer::Start(config);
    ASSERT_TRUE(started.ok()) << started.status();
    shards_[s] = *std::move(started);
    if (config.auth && admin_token_.empty()) {
      // The first shard's bootstrap admin token is signed: it administers every shard.
      std::ifstream in(config.engine.data_dir + "/admin-token");
      std::getline(in, admin_token_);
    }
    addresses_[s] = shards_[s]->address();
    clients_[s] = ClientFor(addresses_[s]);
  }

  std::unique_ptr<client::MemoryClient> ClientFor(const std::string& target,
                                                  const std::string& token = "") {
    client::ClientConfig config;
    config.target = target;
    config.token = token.empty() ? admin_token_ : token;
    auto c = std::make_unique<client::MemoryClient>(config);
    EXPECT_TRUE(c->WaitForReady(std::chrono::seconds(10)).ok()) << target;
    return c;
  }

  /// The README's configuration with this test's shard addresses (the first `shards` of them),
  /// port and paths.
  void StartNginx(int shards = kShards) {
    std::ifstream in(ELLA_NGINX_TEMPLATE);
    ASSERT_TRUE(in) << ELLA_NGINX_TEMPLATE;
    std::string conf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::string servers;
    for (int i = 0; i < shards; ++i) {
      absl::StrAppend(&servers, "    server ", addresses_[i], " max_fails=0;\n");
    }
    const std::string listen = absl::StrCat("127.0.0.1:", FreePort());
    conf = absl::StrReplaceAll(conf, {{"    server shard-0.ella:50051 max_fails=0;\n"
                                       "    server shard-1.ella:50051 max_fails=0;\n"
                                       "    server shard-2.ella:50051 max_fails=0;\n",
                                       servers},
                                      {"listen 0.0.0.0:50050", "listen " + listen},
                                      {"/var/lib/ella-proxy", dir_.Sub("nginx")}});
    ASSERT_NE(conf.find(addresses_[0]), std::string::npos) << "the template's shard list moved";
    if (::geteuid() == 0) conf = "user root;\n" + conf;
    std::filesystem::create_directories(dir_.Sub("nginx"));
    std::ofstream(dir_.Sub("nginx.conf")) << conf;
    const std::string binary = NginxBinary(), prefix = dir_.Sub("nginx") + "/",
                      config = dir_.Sub("nginx.conf"), error_log = dir_.Sub("nginx/error.log");
    std::vector<char*> argv = {const_cast<char*>(binary.c_str()),    const_cast<char*>("-p"),
                               const_cast<char*>(prefix.c_str()),    const_cast<char*>("-c"),
                               const_cast<char*>(config.c_str()),    const_cast<char*>("-e"),
                               const_cast<char*>(error_log.c_str()), nullptr};
    ASSERT_EQ(::posix_spawn(&nginx_, binary.c_str(), nullptr, nullptr, argv.data(), environ), 0);
    proxy_address_ = listen;
    proxy_ = ClientFor(listen);
  }

  /// The shard whose ListAgents has the agent, or -1; fails when more than one has it.
  int OwnerOf(const std::string& agent) {
    int owner = -1;
    for (int s = 0; s < kShards; ++s) {
      if (clients_[s]->GetAgent(agent).ok()) {
        EXPECT_EQ(owner, -1) << agent << " is on two shards";
        owner = s;
      }
    }
    return owner;
  }

  /// Set before SetUp: every shard runs with --auth and this token signing key.
  std::string signing_key_file_;
  std::string admin_token_;
  TempDir dir_;
  std::unique_ptr<MemoryServer> shards_[kShards];
  std::string addresses_[kShards];
  std::unique_ptr<client::MemoryClient> clients_[kShards];
  pid_t nginx_ = 0;
  std::string proxy_address_;
  std::unique_ptr<client::MemoryClient> proxy_;
};

TEST_F(ShardingTest, EachAgentLivesOnOneShardAndOnlyItsShardsFailureReachesIt) {
  for (int i = 0; i < kAgents; ++i) {
    v1::CreateAgentRequest create;
    create.set_agent_id(AgentName(i));
    ASSERT_TRUE(proxy_->CreateAgent(create).ok()) << AgentName(i);
    ASSERT_TRUE(proxy_->AddEvents(AgentName(i), {EventOf(i), EventOf(i + 1000)}).ok());
  }
  std::map<std::string, int> owner;
  std::vector<int> per_shard(kShards, 0);
  for (int i = 0; i < kAgents; ++i) {
    const int s = OwnerOf(AgentName(i));
    ASSERT_GE(s, 0) << AgentName(i) << " is on no shard";
    owner[AgentName(i)] = s;
    ++per_shard[s];
  }
  for (int s = 0; s < kShards; ++s) EXPECT_GT(per_shard[s], 0) << "shard " << s << " is unused";
  // Through the proxy every call answers as the agent's own server does.
  for (int i = 0; i < kAgents; i += 7) {
    const std::string agent = AgentName(i);
    EXPECT_EQ(Ids(proxy_->Retrieve(QueryOf(agent))),
              Ids(clients_[owner[agent]]->Retrieve(QueryOf(agent))));
    EXPECT_EQ(proxy_->GetEvent(agent, 2)->description(), EventOf(i + 1000).description());
  }

  // One shard down: only its agents fail, UNAVAILABLE, and they come back with it.
  const int down = 1;
  shards_[down].reset();
  for (int i = 0; i < kAgents; ++i) {
    const absl::Status s = proxy_->GetAgent(AgentName(i)).status();
    if (owner[AgentName(i)] == down) {
      EXPECT_EQ(s.code(), absl::StatusCode::kUnavailable) << AgentName(i) << ": " << s;
      EXPECT_NE(s.message().find("shard is unavailable"), std::string::npos) << s;
    } else {
      EXPECT_TRUE(s.ok()) << AgentName(i) << ": " << s;
    }
  }
  StartShard(down, addresses_[down]);
  for (int i = 0; i < kAgents; ++i) {
    EXPECT_TRUE(proxy_->GetAgent(AgentName(i)).ok()) << AgentName(i);
  }
}

/// Adding a shard: consistent hashing sends some agents to the new shard only, and a rebalance
/// moves exactly those, memory and all, through the proxy.
TEST_F(ShardingTest, AddingAShardMovesAgentsToItOnlyAndRebalanceCarriesTheirMemory) {
  StopNginx();
  StartNginx(kShards - 1);
  constexpr int kMany = 90;
  std::map<std::string, std::vector<uint64_t>> before;
  for (int i = 0; i < kMany; ++i) {
    v1::CreateAgentRequest create;
    create.set_agent_id(AgentName(i));
    ASSERT_TRUE(proxy_->CreateAgent(create).ok()) << AgentName(i);
    ASSERT_TRUE(proxy_->AddEvents(AgentName(i), {EventOf(i), EventOf(i + 1000)}).ok());
    before[AgentName(i)] = Ids(proxy_->Retrieve(QueryOf(AgentName(i))));
  }
  ASSERT_TRUE(clients_[kShards - 1]->ListAgents()->empty());
  std::map<std::string, int> old_owner;
  for (const auto& [agent, ids] : before) old_owner[agent] = OwnerOf(agent);

  StopNginx();
  StartNginx(kShards);
  client::ShardFanout fanout({std::begin(addresses_), std::end(addresses_)}, {});
  absl::StatusOr<std::vector<client::ShardFanout::Move>> planned =
      fanout.Rebalance(*proxy_, /*dry_run=*/true);
  ASSERT_TRUE(planned.ok()) << planned.status();
  ASSERT_FALSE(planned->empty()) << "the new shard took no agent";
  absl::StatusOr<std::vector<client::ShardFanout::Move>> moved =
      fanout.Rebalance(*proxy_, /*dry_run=*/false);
  ASSERT_TRUE(moved.ok()) << moved.status();
  ASSERT_EQ(moved->size(), planned->size());
  std::set<std::string> moved_agents;
  for (const client::ShardFanout::Move& m : *moved) {
    moved_agents.insert(m.agent_id);
    EXPECT_EQ(m.events, 2u) << m.agent_id;
    EXPECT_GT(m.archive_bytes, 0u) << m.agent_id;
  }
  for (const auto& [agent, ids] : before) {
    const int owner = OwnerOf(agent);
    EXPECT_EQ(owner, moved_agents.contains(agent) ? kShards - 1 : old_owner[agent]) << agent;
    EXPECT_EQ(Ids(proxy_->Retrieve(QueryOf(agent))), ids) << agent;
  }
  std::printf("adding shard %d of %d moved %zu of %d agents (%.0f%%), all to the new shard\n",
              kShards, kShards, moved->size(), kMany, 100.0 * moved->size() / kMany);
  absl::StatusOr<std::vector<client::ShardFanout::Move>> again =
      fanout.Rebalance(*proxy_, /*dry_run=*/false);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_TRUE(again->empty());

  // An agent on two shards (a move cut short before the delete) stops it before any move.
  v1::CreateAgentRequest twice;
  twice.set_agent_id("on two shards");
  ASSERT_TRUE(clients_[0]->CreateAgent(twice).ok());
  ASSERT_TRUE(clients_[1]->CreateAgent(twice).ok());
  const absl::Status refused = fanout.Rebalance(*proxy_, /*dry_run=*/false).status();
  EXPECT_EQ(refused.code(), absl::StatusCode::kFailedPrecondition) << refused;
  EXPECT_NE(refused.message().find("\"on two shards\""), std::string::npos) << refused;
}

/// ella-bench's load mode through the proxy, then straight at one shard holding as many agents.
/// Prints both p99s; asserts only that every call succeeded and each agent stayed on one shard.
/// ELLA_LOAD_SECONDS and ELLA_LOAD_AGENTS make it a longer measurement.
TEST_F(ShardingTest, TheLoadModeRunsThroughTheProxy) {
  const auto env = [](const char* name, size_t fallback) {
    const char* value = std::getenv(name);
    return value != nullptr ? static_cast<size_t>(std::atol(value)) : fallback;
  };
  tools::bench::LoadConfig load;
  load.agents = env("ELLA_LOAD_AGENTS", 60);
  load.duration_s = static_cast<double>(env("ELLA_LOAD_SECONDS", 3));
  load.client_threads = 4;
  load.target = proxy_address_;
  absl::StatusOr<tools::bench::LoadResult> proxied = tools::bench::RunLoad(load);
  ASSERT_TRUE(proxied.ok()) << proxied.status();
  EXPECT_EQ(proxied->errors, 0u);
  EXPECT_EQ(proxied->calls, 2 * load.agents * static_cast<size_t>(load.duration_s));
  std::vector<int> per_shard(kShards, 0);
  for (size_t a = 0; a < load.agents; ++a) {
    const std::string agent = absl::StrCat("load-agent-", a);
    const int s = OwnerOf(agent);
    ASSERT_GE(s, 0) << agent;
    ++per_shard[s];
    EXPECT_EQ(clients_[s]->GetAgent(agent)->event_count(), static_cast<uint64_t>(load.duration_s))
        << agent;
  }

  // The same load through nginx to one fresh shard, and straight at another fresh server:
  // what the proxy hop costs, and what spreading over three processes costs on this machine.
  const auto fresh_server = [&](const std::string& name) {
    ServerConfig config;
    config.listen = "127.0.0.1:0";
    config.engine.data_dir = dir_.Sub(name);
    absl::StatusOr<std::unique_ptr<MemoryServer>> started = MemoryServer::Start(config);
    EXPECT_TRUE(started.ok()) << started.status();
    return started.ok() ? *std::move(started) : nullptr;
  };
  StopNginx();
  shards_[0] = fresh_server("fresh-shard");
  ASSERT_NE(shards_[0], nullptr);
  addresses_[0] = shards_[0]->address();
  StartNginx(1);
  load.target = proxy_address_;
  absl::StatusOr<tools::bench::LoadResult> one_shard = tools::bench::RunLoad(load);
  ASSERT_TRUE(one_shard.ok()) << one_shard.status();
  EXPECT_EQ(one_shard->errors, 0u);
  std::unique_ptr<MemoryServer> single = fresh_server("direct");
  ASSERT_NE(single, nullptr);
  load.target = single->address();
  absl::StatusOr<tools::bench::LoadResult> direct = tools::bench::RunLoad(load);
  ASSERT_TRUE(direct.ok()) << direct.status();
  EXPECT_EQ(direct->errors, 0u);
  std::printf("load, %zu agents for %.0f s, 4 client threads (agents per shard %d/%d/%d):\n",
              load.agents, load.duration_s, per_shard[0], per_shard[1], per_shard[2]);
  for (const auto& [what, r] : {std::pair{"nginx, 3 shards", &*proxied},
                                {"nginx, 1 shard ", &*one_shard},
                                {"direct, 1 server", &*direct}}) {
    std::printf(
        "  %s: AddEvents p50 %.2f / p99 %.2f ms (p99 x%.2f of direct), Retrieve p50 "
        "%.2f / p99 %.2f ms (p99 x%.2f)\n",
        what, r->add_p50_ms, r->add_p99_ms, r->add_p99_ms / std::max(direct->add_p99_ms, 1e-9),
        r->retrieve_p50_ms, r->retrieve_p99_ms,
        r->retrieve_p99_ms / std::max(direct->retrieve_p99_ms, 1e-9));
  }
}

/// The same deployment with authentication: every shard holds the same token signing key.
class SignedShardingTest : public ShardingTest {
 protected:
  void SetUp() override {
    signing_key_file_ = dir_.Sub("shards.key");
    std::ofstream(signing_key_file_) << "the deployment's token signing key, 32 bytes or more\n";
    std::filesystem::permissions(signing_key_file_, std::filesystem::perms::owner_read);
    ShardingTest::SetUp();
  }

  client::ShardFanout Fanout() {
    client::ClientConfig base;
    base.token = admin_token_;
    return client::ShardFanout({std::begin(addresses_), std::end(addresses_)}, base);
  }

  /// Whether the shard accepts the token (a call it authenticates may still be NOT_FOUND).
  bool Accepts(int s, const std::string& token, const std::string& agent) {
    return ClientFor(addresses_[s], token)->GetAgent(agent).status().code() !=
           absl::StatusCode::kUnauthenticated;
  }
};

TEST_F(SignedShardingTest, TokensWorkOnEveryShardAndRevocationsReachThemAll) {
  constexpr int kFew = 30;
  std::set<std::string> created;
  for (int i = 0; i < kFew; ++i) {
    v1::CreateAgentRequest create;
    create.set_agent_id(AgentName(i));
    ASSERT_TRUE(proxy_->CreateAgent(create).ok()) << AgentName(i);
    created.insert(AgentName(i));
  }
  // Through the proxy ListAgents reaches one shard; the fan-out asks each.
  client::ShardFanout fanout = Fanout();
  absl::StatusOr<std::vector<v1::Agent>> listed = fanout.ListAgents();
  ASSERT_TRUE(listed.ok()) << listed.status();
  std::set<std::string> seen;
  for (const v1::Agent& a : *listed) seen.insert(a.agent_id());
  EXPECT_EQ(seen, created);
  EXPECT_EQ(listed->size(), created.size()) << "an agent listed twice";

  v1::CreateTokenRequest request;
  request.set_role(v1::ROLE_AGENT);
  request.add_agent_ids(AgentName(3));
  absl::StatusOr<v1::CreateTokenResponse> token = fanout.CreateToken(request);
  ASSERT_TRUE(token.ok()) << token.status();
  const std::string secret = token->secret();
  // Issued by shard 0, accepted by the agent's shard wherever the hash put it.
  std::unique_ptr<client::MemoryClient> agent = ClientFor(proxy_address_, secret);
  EXPECT_TRUE(agent->GetAgent(AgentName(3)).ok());
  EXPECT_EQ(agent->GetAgent(AgentName(4)).status().code(), absl::StatusCode::kPermissionDenied);
  for (int s = 0; s < kShards; ++s) EXPECT_TRUE(Accepts(s, secret, AgentName(3))) << s;

  // A shard down during the revocation: the fan-out says so, and that shard still accepts
  // the token when it is back, until the revocations are synced.
  const int down = 2;
  shards_[down].reset();
  const absl::Status partial = fanout.RevokeToken(token->token().token_id());
  EXPECT_EQ(partial.code(), absl::StatusCode::kUnavailable) << partial;
  EXPECT_NE(partial.message().find("shard 2"), std::string::npos) << partial;
  StartShard(down, addresses_[down]);
  EXPECT_FALSE(Accepts(0, secret, AgentName(3)));
  EXPECT_FALSE(Accepts(1, secret, AgentName(3)));
  EXPECT_TRUE(Accepts(down, secret, AgentName(3)));
  client::ShardFanout again = Fanout();
  absl::StatusOr<size_t> copied = again.SyncRevocations();
  ASSERT_TRUE(copied.ok()) << copied.status();
  EXPECT_EQ(*copied, 1u);
  for (int s = 0; s < kShards; ++s) EXPECT_FALSE(Accepts(s, secret, AgentName(3))) << s;
  EXPECT_EQ(agent->GetAgent(AgentName(3)).status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(*again.SyncRevocations(), 0u);

  absl::StatusOr<v1::ListTokensResponse> tokens = again.ListTokens();
  ASSERT_TRUE(tokens.ok()) << tokens.status();
  EXPECT_EQ(tokens->tokens_size(), kShards) << "each shard's bootstrap admin token";
  ASSERT_EQ(tokens->revoked_token_ids_size(), 1);
  EXPECT_EQ(tokens->revoked_token_ids(0), token->token().token_id());
  EXPECT_EQ(again.RevokeToken("tok_0123456789abcdef").code(), absl::StatusCode::kNotFound);

  std::filesystem::create_directories(dir_.Sub("backup"));
  absl::StatusOr<std::vector<v1::CheckpointResponse>> backups =
      again.Checkpoint(dir_.Sub("backup"));
  ASSERT_TRUE(backups.ok()) << backups.status();
  ASSERT_EQ(backups->size(), static_cast<size_t>(kShards));
  for (int s = 0; s < kShards; ++s) {
    EXPECT_TRUE(std::filesystem::exists(dir_.Sub("backup/shard-" + std::to_string(s))));
  }
}

TEST(AgentHeaderTest, PercentEncodesWhatMetadataCannotCarry) {
  EXPECT_EQ(client::AgentHeaderValue("alice"), "alice");
  EXPECT_EQ(client::AgentHeaderValue("agent 7 café"), "agent 7 caf%C3%A9");
  EXPECT_EQ(client::AgentHeaderValue("100%"), "100%25");
  EXPECT_NE(client::AgentHeaderValue("a%41"), client::AgentHeaderValue("aA"));
}

}  // namespace
}  // namespace ella::server
