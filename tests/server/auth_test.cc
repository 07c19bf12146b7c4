// Authentication and authorisation end to end: every RPC with every kind of caller, token
// persistence (hashed), revocation, the refusal to serve remotely without auth, TLS, and
// checkpoints restored by a second server.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "ella/client/memory_client.h"
#include "ella/server/memory_server.h"
#include "temp_dir.h"

namespace ella::server {
namespace {

namespace v1 = ::ella::memory::v1;
using ::ella::testing::TempDir;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

v1::Event OneEvent() {
  v1::Event e;
  e.mutable_created_at()->set_seconds(1746090000);
  e.set_description("Bob talked about the party");
  e.mutable_location()->set_x(1);
  e.mutable_location()->set_y(2);
  return e;
}

class AuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_.listen = "127.0.0.1:0";
    config_.engine.data_dir = dir_.Sub("data");
    config_.auth = true;
    config_.admin_token_file = dir_.Sub("admin-token");
    Start();
  }

  void Start() {
    absl::StatusOr<std::unique_ptr<MemoryServer>> started = MemoryServer::Start(config_);
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = *std::move(started);
    std::string secret = ReadAll(config_.admin_token_file);
    while (!secret.empty() && secret.back() == '\n') secret.pop_back();
    admin_secret_ = secret;
    admin_ = ClientWith(admin_secret_);
  }

  std::unique_ptr<client::MemoryClient> ClientWith(const std::string& token) {
    client::ClientConfig config;
    config.target = server_->address();
    config.token = token;
    return std::make_unique<client::MemoryClient>(config);
  }

  std::string CreateToken(v1::Role role, std::vector<std::string> agents) {
    v1::CreateTokenRequest request;
    request.set_role(role);
    request.set_name("test");
    for (const std::string& a : agents) request.add_agent_ids(a);
    absl::StatusOr<v1::CreateTokenResponse> created = admin_->CreateToken(request);
    EXPECT_TRUE(created.ok()) << created.status();
    return created.ok() ? created->secret() : "";
  }

  void CreateAgentWithEvent(const std::string& id) {
    v1::CreateAgentRequest request;
    request.set_agent_id(id);
    ASSERT_TRUE(admin_->CreateAgent(request).ok());
    ASSERT_TRUE(admin_->AddEvents(id, {OneEvent()}).ok());
  }

  TempDir dir_;
  ServerConfig config_;
  std::unique_ptr<MemoryServer> server_;
  std::string admin_secret_;
  std::unique_ptr<client::MemoryClient> admin_;
};

/// One RPC as a probe: what it needs (read or write on an agent, or admin) and how to call it.
struct Probe {
  enum Need { kRead, kWrite, kAdmin };
  std::string name;
  Need need;
  std::function<absl::Status(client::MemoryClient&, const std::string& agent)> call;
};

std::vector<Probe> AllProbes(const std::string& scratch_dir) {
  auto counter = std::make_shared<int>(0);
  return {
      {"GetAgent", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) { return c.GetAgent(a).status(); }},
      {"AddEvents", Probe::kWrite,
       [](client::MemoryClient& c, const std::string& a) {
         return c.AddEvents(a, {OneEvent()}).status();
       }},
      {"GetEvent", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) { return c.GetEvent(a, 1).status(); }},
      {"ListEvents", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::ListEventsRequest r;
         r.set_agent_id(a);
         return c.ListEvents(r).status();
       }},
      {"DeleteEvents", Probe::kWrite,
       [](client::MemoryClient& c, const std::string& a) {
         return c.DeleteEvents(a, {999999}).status();
       }},
      {"Retrieve(read_only)", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::RetrieveRequest r;
         r.set_agent_id(a);
         r.set_text("party");
         r.set_read_only(true);
         return c.Retrieve(r).status();
       }},
      {"Retrieve(touching)", Probe::kWrite,
       [](client::MemoryClient& c, const std::string& a) {
         v1::RetrieveRequest r;
         r.set_agent_id(a);
         r.set_text("party");
         return c.Retrieve(r).status();
       }},
      {"UpsertNodes", Probe::kWrite,
       [](client::MemoryClient& c, const std::string& a) {
         v1::UpsertNodesRequest r;
         r.set_agent_id(a);
         r.add_nodes()->set_name("Old Cafe");
         return c.UpsertNodes(r).status();
       }},
      {"GetNode", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::GetNodeRequest r;
         r.set_agent_id(a);
         r.set_name("Old Cafe");
         return c.GetNode(r).status();
       }},
      {"ListNodes", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::ListNodesRequest r;
         r.set_agent_id(a);
         return c.ListNodes(r).status();
       }},
      {"DeleteNode", Probe::kWrite,
       [](client::MemoryClient& c, const std::string& a) {
         v1::DeleteNodeRequest r;
         r.set_agent_id(a);
         r.set_name("ghost");
         return c.DeleteNode(r).status();
       }},
      {"DeclarePredicates", Probe::kWrite,
       [](client::MemoryClient& c, const std::string& a) {
         v1::DeclarePredicatesRequest r;
         r.set_agent_id(a);
         r.add_predicates()->set_name("lives_at");
         return c.DeclarePredicates(r).status();
       }},
      {"AddKnowledge", Probe::kWrite,
       [](client::MemoryClient& c, const std::string& a) {
         v1::AddKnowledgeRequest r;
         r.set_agent_id(a);
         r.set_create_missing_nodes(true);
         v1::KnowledgeItem* i = r.add_items();
         i->set_subject("Bob");
         i->set_predicate("likes");
         i->set_object("Old Cafe");
         i->mutable_valid_from()->set_seconds(1746090000);
         return c.AddKnowledge(r).status();
       }},
      {"QueryKnowledge", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::QueryKnowledgeRequest r;
         r.set_agent_id(a);
         r.set_text("cafe");
         r.set_top_k(1);
         return c.QueryKnowledge(r).status();
       }},
      {"Neighbors", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::NeighborsRequest r;
         r.set_agent_id(a);
         r.set_name("Bob");
         return c.Neighbors(r).status();
       }},
      {"MultiHop", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::MultiHopRequest r;
         r.set_agent_id(a);
         r.set_text("where does Bob go");
         r.set_top_k(1);
         return c.MultiHop(r).status();
       }},
      {"History", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::HistoryRequest r;
         r.set_agent_id(a);
         r.set_subject("Bob");
         r.set_predicate("likes");
         return c.History(r).status();
       }},
      {"ImportSeedKnowledge", Probe::kWrite,
       [](client::MemoryClient& c, const std::string& a) {
         v1::ImportSeedKnowledgeRequest r;
         r.set_agent_id(a);
         r.set_json(R"({"name": "Bob"})");
         r.mutable_time()->set_seconds(1746090000);
         return c.ImportSeedKnowledge(r).status();
       }},
      {"Context(read_only)", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::ContextRequest r;
         r.set_agent_id(a);
         r.set_text("party");
         r.mutable_time()->set_seconds(1746090000);
         r.set_read_only(true);
         return c.Context(r).status();
       }},
      {"Context(touching)", Probe::kWrite,
       [](client::MemoryClient& c, const std::string& a) {
         v1::ContextRequest r;
         r.set_agent_id(a);
         r.set_text("party");
         r.mutable_time()->set_seconds(1746090000);
         return c.Context(r).status();
       }},
      {"IntegrateVoxels", Probe::kWrite,
       [](client::MemoryClient& c, const std::string& a) {
         v1::IntegrateVoxelsRequest r;
         r.set_agent_id(a);
         r.set_voxel_size_m(0.1);
         v1::VoxelBlock* b = r.add_blocks();
         b->add_indices(0);
         b->add_hits(1);
         return c.IntegrateVoxels(r).status();
       }},
      {"ObserveObjects", Probe::kWrite,
       [](client::MemoryClient& c, const std::string& a) {
         v1::ObserveObjectsRequest r;
         r.set_agent_id(a);
         r.mutable_time()->set_seconds(1746090000);
         v1::ObjectObservation* o = r.add_observations();
         o->set_tag("bench");
         o->add_points(1.0f);
         o->add_points(2.0f);
         o->add_points(0.0f);
         o->add_feature(1.0f);
         o->add_feature(0.0f);
         return c.ObserveObjects(r).status();
       }},
      {"ListPlaces", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::ListPlacesRequest r;
         r.set_agent_id(a);
         return c.ListPlaces(r).status();
       }},
      {"GetOccupancyMap", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::GetOccupancyMapRequest r;
         r.set_agent_id(a);
         return c.GetOccupancyMap(r).status();
       }},
      {"PlanPath", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::PlanPathRequest r;
         r.set_agent_id(a);
         return c.PlanPath(r).status();
       }},
      {"GetObject", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::GetObjectRequest r;
         r.set_agent_id(a);
         r.set_object_id(1);
         return c.GetObject(r).status();
       }},
      {"ListObjects", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::ListObjectsRequest r;
         r.set_agent_id(a);
         return c.ListObjects(r).status();
       }},
      {"GetRegions", Probe::kRead,
       [](client::MemoryClient& c, const std::string& a) {
         v1::GetRegionsRequest r;
         r.set_agent_id(a);
         return c.GetRegions(r).status();
       }},
      {"CreateAgent", Probe::kAdmin,
       [counter](client::MemoryClient& c, const std::string&) {
         v1::CreateAgentRequest r;
         r.set_agent_id("made-" + std::to_string((*counter)++));
         return c.CreateAgent(r).status();
       }},
      {"DeleteAgent", Probe::kAdmin,
       [](client::MemoryClient& c, const std::string&) { return c.DeleteAgent("ghost"); }},
      {"CreateToken", Probe::kAdmin,
       [](client::MemoryClient& c, const std::string&) {
         v1::CreateTokenRequest r;
         r.set_role(v1::ROLE_OBSERVER);
         return c.CreateToken(r).status();
       }},
      {"ListTokens", Probe::kAdmin,
       [](client::MemoryClient& c, const std::string&) { return c.ListTokens().status(); }},
      {"RevokeToken", Probe::kAdmin,
       [](client::MemoryClient& c, const std::string&) { return c.RevokeToken("tok_none"); }},
      {"Checkpoint", Probe::kAdmin,
       [counter, scratch_dir](client::MemoryClient& c, const std::string&) {
         return c.Checkpoint(scratch_dir + "/cp-" + std::to_string((*counter)++)).status();
       }},
      {"ExportAgent", Probe::kAdmin,
       [](client::MemoryClient& c, const std::string& agent) {
         return c.ExportAgent(agent, [](const std::string&) { return absl::OkStatus(); });
       }},
      {"ImportAgent", Probe::kAdmin,
       [](client::MemoryClient& c, const std::string& agent) {
         // An archive of the agent itself, replacing it: the admin's call succeeds.
         std::string archive;
         // A caller that may not export sends a bare header: refused before it is read.
         if (!c.ExportAgent(agent, [&](const std::string& chunk) {
                 archive += chunk;
                 return absl::OkStatus();
               }).ok()) {
           archive = "ELLAAGT1";
         }
         bool sent = false;
         return c
             .ImportAgent(true,
                          [&](std::string& chunk) -> absl::StatusOr<bool> {
                            if (sent) return false;
                            chunk = archive;
                            sent = true;
                            return true;
                          })
             .status();
       }},
  };
}

bool Denied(const absl::Status& s) {
  return s.code() == absl::StatusCode::kPermissionDenied ||
         s.code() == absl::StatusCode::kUnauthenticated;
}

TEST_F(AuthTest, EveryRpcChecksTheCallersToken) {
  CreateAgentWithEvent("alice");
  CreateAgentWithEvent("bob");
  struct Caller {
    std::string name;
    std::string token;
    std::function<absl::StatusCode(const Probe&, const std::string& agent)> expect;
  };
  constexpr auto kOk = absl::StatusCode::kOk;
  constexpr auto kDenied = absl::StatusCode::kPermissionDenied;
  constexpr auto kNoAuth = absl::StatusCode::kUnauthenticated;
  const std::vector<Caller> callers = {
      {"no token", "", [&](const Probe&, const std::string&) { return kNoAuth; }},
      {"garbage", "Bearer nonsense", [&](const Probe&, const std::string&) { return kNoAuth; }},
      {"wrong secret", "ella_0000", [&](const Probe&, const std::string&) { return kNoAuth; }},
      {"agent alice", CreateToken(v1::ROLE_AGENT, {"alice"}),
       [&](const Probe& p, const std::string& a) {
         return p.need != Probe::kAdmin && a == "alice" ? kOk : kDenied;
       }},
      {"observer of alice", CreateToken(v1::ROLE_OBSERVER, {"alice"}),
       [&](const Probe& p, const std::string& a) {
         return p.need == Probe::kRead && a == "alice" ? kOk : kDenied;
       }},
      {"observer of all", CreateToken(v1::ROLE_OBSERVER, {}),
       [&](const Probe& p, const std::string&) { return p.need == Probe::kRead ? kOk : kDenied; }},
      {"admin", admin_secret_, [&](const Probe&, const std::string&) { return kOk; }},
  };
  for (const Probe& probe : AllProbes(dir_.path())) {
    for (const std::string& agent : {std::string("alice"), std::string("bob")}) {
      for (const Caller& caller : callers) {
        std::unique_ptr<client::MemoryClient> c = ClientWith(caller.token);
        const absl::Status s = probe.call(*c, agent);
        const absl::StatusCode want = caller.expect(probe, agent);
        if (want == kOk) {
          EXPECT_FALSE(Denied(s)) << probe.name << " on " << agent << " as " << caller.name << ": "
                                  << s;
        } else {
          EXPECT_EQ(s.code(), want)
              << probe.name << " on " << agent << " as " << caller.name << ": " << s;
        }
      }
    }
  }
}

TEST_F(AuthTest, HealthNeedsNoToken) {
  // What a container's HEALTHCHECK and a load balancer's probe ask, holding no secret.
  absl::StatusOr<bool> serving = ClientWith("")->CheckHealth();
  ASSERT_TRUE(serving.ok()) << serving.status();
  EXPECT_TRUE(*serving);
}

TEST_F(AuthTest, ListAgentsShowsOnlyWhatTheTokenReaches) {
  CreateAgentWithEvent("alice");
  CreateAgentWithEvent("bob");
  const auto names = [&](const std::string& token) {
    std::vector<std::string> out;
    absl::StatusOr<std::vector<v1::Agent>> agents = ClientWith(token)->ListAgents();
    EXPECT_TRUE(agents.ok()) << agents.status();
    if (agents.ok()) {
      for (const v1::Agent& a : *agents) out.push_back(a.agent_id());
    }
    return out;
  };
  EXPECT_EQ(names(CreateToken(v1::ROLE_AGENT, {"bob"})), std::vector<std::string>{"bob"});
  EXPECT_EQ(names(CreateToken(v1::ROLE_OBSERVER, {"alice"})), std::vector<std::string>{"alice"});
  EXPECT_EQ(names(CreateToken(v1::ROLE_OBSERVER, {})), (std::vector<std::string>{"alice", "bob"}));
  EXPECT_EQ(names(admin_secret_), (std::vector<std::string>{"alice", "bob"}));
  EXPECT_EQ(ClientWith("")->ListAgents().status().code(), absl::StatusCode::kUnauthenticated);
}

TEST_F(AuthTest, RevokedTokensFailAndTokensSurviveARestartHashedOnly) {
  CreateAgentWithEvent("alice");
  v1::CreateTokenRequest request;
  request.set_role(v1::ROLE_AGENT);
  request.add_agent_ids("alice");
  absl::StatusOr<v1::CreateTokenResponse> kept = admin_->CreateToken(request);
  absl::StatusOr<v1::CreateTokenResponse> dropped = admin_->CreateToken(request);
  ASSERT_TRUE(kept.ok() && dropped.ok());
  ASSERT_TRUE(admin_->RevokeToken(dropped->token().token_id()).ok());
  EXPECT_EQ(admin_->RevokeToken(dropped->token().token_id()).code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(ClientWith(dropped->secret())->GetAgent("alice").status().code(),
            absl::StatusCode::kUnauthenticated);
  EXPECT_TRUE(ClientWith(kept->secret())->GetAgent("alice").ok());

  admin_.reset();
  server_.reset();
  // No file of the data directory holds a secret, only hashes.
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir_.Sub("data"))) {
    if (!entry.is_regular_file()) continue;
    const std::string bytes = ReadAll(entry.path().string());
    EXPECT_EQ(bytes.find(kept->secret()), std::string::npos) << entry.path();
    EXPECT_EQ(bytes.find(admin_secret_), std::string::npos) << entry.path();
  }
  const std::string first_admin = admin_secret_;
  Start();
  EXPECT_EQ(admin_secret_, first_admin) << "an admin exists: no new bootstrap token";
  EXPECT_TRUE(ClientWith(kept->secret())->GetAgent("alice").ok());
  EXPECT_EQ(ClientWith(dropped->secret())->GetAgent("alice").status().code(),
            absl::StatusCode::kUnauthenticated);
  absl::StatusOr<std::vector<v1::AccessToken>> tokens = admin_->ListTokens();
  ASSERT_TRUE(tokens.ok());
  EXPECT_EQ(tokens->size(), 2u);  // the bootstrap admin and the kept token
}

TEST_F(AuthTest, BadTokenRequestsAreInvalidArguments) {
  v1::CreateTokenRequest request;
  request.set_role(v1::ROLE_AGENT);  // an agent token must name one agent
  EXPECT_EQ(admin_->CreateToken(request).status().code(), absl::StatusCode::kInvalidArgument);
  request.add_agent_ids("a");
  request.add_agent_ids("b");
  EXPECT_EQ(admin_->CreateToken(request).status().code(), absl::StatusCode::kInvalidArgument);
  request.clear_agent_ids();
  request.set_role(v1::ROLE_UNSPECIFIED);
  EXPECT_EQ(admin_->CreateToken(request).status().code(), absl::StatusCode::kInvalidArgument);
  request.set_role(v1::ROLE_ADMIN);
  request.add_agent_ids("a");
  EXPECT_EQ(admin_->CreateToken(request).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ServerStartTest, RefusesARemoteAddressWithoutAuthUnlessTold) {
  TempDir dir;
  ServerConfig config;
  config.listen = "0.0.0.0:0";
  config.engine.data_dir = dir.Sub("data");
  absl::StatusOr<std::unique_ptr<MemoryServer>> refused = MemoryServer::Start(config);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("--auth"), std::string::npos);
  config.allow_unauthenticated_remote = true;
  absl::StatusOr<std::unique_ptr<MemoryServer>> allowed = MemoryServer::Start(config);
  EXPECT_TRUE(allowed.ok()) << allowed.status();
}

TEST_F(AuthTest, ACheckpointTakenWhileServingRestoresEverything) {
  CreateAgentWithEvent("alice");
  std::vector<v1::Event> more;
  for (int i = 0; i < 200; ++i) {
    v1::Event e = OneEvent();
    e.set_description("event number " + std::to_string(i));
    e.mutable_location()->set_x(i);
    more.push_back(e);
  }
  ASSERT_TRUE(admin_->AddEvents("alice", more).ok());
  const std::string out = dir_.Sub("backup");
  absl::StatusOr<v1::CheckpointResponse> done = admin_->Checkpoint(out);
  ASSERT_TRUE(done.ok()) << done.status();
  EXPECT_GT(done->bytes(), 0u);
  EXPECT_EQ(admin_->Checkpoint(out).status().code(), absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(admin_->Checkpoint(dir_.Sub("no/such/parent")).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(admin_->Checkpoint("").status().code(), absl::StatusCode::kInvalidArgument);
  v1::RetrieveRequest q;
  q.set_agent_id("alice");
  q.set_text("event number 7");
  q.mutable_location()->set_x(7);
  q.mutable_location()->set_y(2);
  q.mutable_time()->set_seconds(1746090000);
  q.set_top_k(5);
  q.set_read_only(true);
  absl::StatusOr<v1::RetrieveResponse> before = admin_->Retrieve(q);
  ASSERT_TRUE(before.ok());
  // Written after the checkpoint: not in it.
  ASSERT_TRUE(admin_->AddEvents("alice", {OneEvent()}).ok());

  ServerConfig restored = config_;
  restored.engine.data_dir = out;
  absl::StatusOr<std::unique_ptr<MemoryServer>> second = MemoryServer::Start(restored);
  ASSERT_TRUE(second.ok()) << second.status();
  client::ClientConfig cc;
  cc.target = (*second)->address();
  cc.token = admin_secret_;  // tokens are part of the database
  client::MemoryClient client(cc);
  absl::StatusOr<v1::Agent> agent = client.GetAgent("alice");
  ASSERT_TRUE(agent.ok()) << agent.status();
  EXPECT_EQ(agent->event_count(), 201u);
  absl::StatusOr<std::vector<v1::Event>> events = client.ListEvents([] {
    v1::ListEventsRequest r;
    r.set_agent_id("alice");
    return r;
  }());
  ASSERT_TRUE(events.ok());
  ASSERT_EQ(events->size(), 201u);
  EXPECT_EQ(events->back().description(), "event number 199");
  absl::StatusOr<v1::RetrieveResponse> after = client.Retrieve(q);
  ASSERT_TRUE(after.ok());
  ASSERT_EQ(after->results_size(), before->results_size());
  for (int i = 0; i < after->results_size(); ++i) {
    EXPECT_EQ(after->results(i).event().event_id(), before->results(i).event().event_id());
    EXPECT_EQ(after->results(i).score(), before->results(i).score());
  }
}

}  // namespace
}  // namespace ella::server
