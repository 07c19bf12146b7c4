#include "ella/engine/core/agent_registry.h"

#include <gtest/gtest.h>

#include "engine_fixture.h"

namespace ella::engine {
namespace {

using ::ella::testing::EngineTest;

class AgentRegistryTest : public EngineTest {};

TEST_F(AgentRegistryTest, CreateResolvesTheBuiltInEmbeddingSpec) {
  const AgentInfo info = CreateAgent("alice");
  EXPECT_EQ(info.agent_id, "alice");
  EXPECT_EQ(info.embedding.text_model, "ella-hash-text-v1");
  EXPECT_EQ(info.embedding.text_dim, 384u);
  EXPECT_EQ(info.embedding.image_model, "ella-grid-image-v1");
  EXPECT_EQ(info.embedding.image_dim, 384u);
  EXPECT_EQ(info.event_count, 0u);
}

TEST_F(AgentRegistryTest, DuplicateIsAlreadyExistsAndUnknownIsNotFound) {
  CreateAgent("alice");
  AgentSpec again;
  again.agent_id = "alice";
  EXPECT_EQ(engine_->agents().Create(again, 0).status().code(), absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(engine_->agents().Get("bob").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(engine_->agents().Delete("bob").code(), absl::StatusCode::kNotFound);
}

TEST_F(AgentRegistryTest, RejectsBadAgentIdsNamingTheField) {
  for (const std::string& id :
       {std::string(), std::string(129, 'a'), std::string("a\nb"), std::string("\xC3\x28")}) {
    AgentSpec spec;
    spec.agent_id = id;
    const absl::Status s = engine_->agents().Create(spec, 0).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << id;
    EXPECT_NE(s.message().find("agent_id"), absl::string_view::npos) << s;
  }
  AgentSpec longest;
  longest.agent_id = std::string(128, 'a');
  EXPECT_TRUE(engine_->agents().Create(longest, 0).ok());
  EXPECT_TRUE(engine_->agents().List().size() == 1);
}

TEST_F(AgentRegistryTest, ExternalModelsNeedADimension) {
  AgentSpec spec;
  spec.agent_id = "paper";
  spec.embedding.text_model = "text-embedding-3-small";
  const absl::Status s = engine_->agents().Create(spec, 0).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("text_dim"), absl::string_view::npos);
  spec.embedding = EmbeddingSpec{"text-embedding-3-small", 1536, "clip-vit-b-32", 512};
  absl::StatusOr<AgentInfo> info = engine_->agents().Create(spec, 0);
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ(info->embedding.image_dim, 512u);
  spec.agent_id = "bad-image";
  spec.embedding = EmbeddingSpec{"", 0, "", 100};  // built-in image model is 384-d
  EXPECT_EQ(engine_->agents().Create(spec, 0).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST_F(AgentRegistryTest, OpenNamesABadStorageSetting) {
  engine_.reset();
  Engine::Config config;
  config.data_dir = dir_.Sub("db");
  config.spatial_write_buffer_bytes = 4096;
  const absl::Status status = Engine::Open(config).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("--spatial-write-buffer-mb"), std::string::npos) << status;
}

TEST_F(AgentRegistryTest, ListIsOrderedAndSurvivesReopen) {
  AgentSpec spec;
  spec.agent_id = "zoe";
  spec.display_name = "Zoe";
  spec.profile = {{"occupation", "baker"}};
  ASSERT_TRUE(engine_->agents().Create(spec, 1234).ok());
  CreateAgent("adam");
  Reopen();
  const std::vector<AgentInfo> agents = engine_->agents().List();
  ASSERT_EQ(agents.size(), 2u);
  EXPECT_EQ(agents[0].agent_id, "adam");
  EXPECT_EQ(agents[1].agent_id, "zoe");
  EXPECT_EQ(agents[1].display_name, "Zoe");
  EXPECT_EQ(agents[1].profile.at("occupation"), "baker");
  EXPECT_EQ(agents[1].created_at, 1234);
}

TEST_F(AgentRegistryTest, DeleteRemovesAllMemoryAndTheIdCanBeReused) {
  CreateAgent("alice");
  std::vector<Event> events = {MakeEvent(testing::kDay1, 1, 2, "saw a dog")};
  const auto ids = engine_->episodic().AddEvents("alice", events);
  ASSERT_TRUE(ids.ok());
  ASSERT_TRUE(engine_->agents().Delete("alice").ok());
  EXPECT_EQ(engine_->episodic().GetEvent("alice", (*ids)[0]).status().code(),
            absl::StatusCode::kNotFound);
  Reopen();
  EXPECT_EQ(engine_->agents().Get("alice").status().code(), absl::StatusCode::kNotFound);
  const AgentInfo again = CreateAgent("alice");
  EXPECT_EQ(again.event_count, 0u);
  EpisodicStore::ListPage page = *engine_->episodic().ListEvents("alice", {}, 0, 100);
  EXPECT_TRUE(page.events.empty());  // the old agent's range stays deleted under a new prefix
}

}  // namespace
}  // namespace ella::engine
