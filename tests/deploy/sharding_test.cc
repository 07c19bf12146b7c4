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
#include "ella/server/memory_server.h"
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

  void TearDown() override {
    if (nginx_ > 0) {
      ::kill(nginx_, SIGTERM);
      ::waitpid(nginx_, nullptr, 0);
    }
  }

  void StartShard(int s, const std::string& listen) {
    ServerConfig config;
    config.listen = listen;
    config.engine.data_dir = dir_.Sub("shard-" + std::to_string(s));
    absl::StatusOr<std::unique_ptr<MemoryServer>> started = MemoryServer::Start(config);
    ASSERT_TRUE(started.ok()) << started.status();
    shards_[s] = *std::move(started);
    addresses_[s] = shards_[s]->address();
    clients_[s] = ClientFor(addresses_[s]);
  }

  static std::unique_ptr<client::MemoryClient> ClientFor(const std::string& target) {
    client::ClientConfig config;
    config.target = target;
    auto c = std::make_unique<client::MemoryClient>(config);
    EXPECT_TRUE(c->WaitForReady(std::chrono::seconds(10)).ok()) << target;
    return c;
  }

  /// The README's configuration with this test's shard addresses, port and paths.
  void StartNginx() {
    std::ifstream in(ELLA_NGINX_TEMPLATE);
    ASSERT_TRUE(in) << ELLA_NGINX_TEMPLATE;
    std::string conf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::string servers;
    for (const std::string& a : addresses_) {
      absl::StrAppend(&servers, "    server ", a, " max_fails=0;\n");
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

  TempDir dir_;
  std::unique_ptr<MemoryServer> shards_[kShards];
  std::string addresses_[kShards];
  std::unique_ptr<client::MemoryClient> clients_[kShards];
  pid_t nginx_ = 0;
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

TEST(AgentHeaderTest, PercentEncodesWhatMetadataCannotCarry) {
  EXPECT_EQ(client::AgentHeaderValue("alice"), "alice");
  EXPECT_EQ(client::AgentHeaderValue("agent 7 café"), "agent 7 caf%C3%A9");
  EXPECT_EQ(client::AgentHeaderValue("100%"), "100%25");
  EXPECT_NE(client::AgentHeaderValue("a%41"), client::AgentHeaderValue("aA"));
}

}  // namespace
}  // namespace ella::server
