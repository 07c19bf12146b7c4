#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "ella/engine/engine.h"
#include "temp_dir.h"

namespace ella::testing {

constexpr engine::TimeMicros kHour = 3600LL * 1000000;
/// 2025-05-01T09:00:00Z: the first simulated morning.
constexpr engine::TimeMicros kDay1 = 1746090000LL * 1000000;

/// A real engine over RocksDB in a temp dir, reopenable to test persistence.
class EngineTest : public ::testing::Test {
 protected:
  void SetUp() override { Open(); }

  void Open() {
    engine::Engine::Config config;
    config.data_dir = dir_.Sub("db");
    config.limits = limits_;
    absl::StatusOr<std::unique_ptr<engine::Engine>> opened = engine::Engine::Open(config);
    ASSERT_TRUE(opened.ok()) << opened.status();
    engine_ = *std::move(opened);
  }
  void Reopen() {
    engine_.reset();
    Open();
  }

  engine::AgentInfo CreateAgent(const std::string& id, engine::EmbeddingSpec spec = {}) {
    engine::AgentSpec agent;
    agent.agent_id = id;
    agent.embedding = spec;
    absl::StatusOr<engine::AgentInfo> info = engine_->agents().Create(agent, 0);
    EXPECT_TRUE(info.ok()) << info.status();
    return info.ok() ? *info : engine::AgentInfo{};
  }

  static engine::Event MakeEvent(engine::TimeMicros at, double x, double y,
                                 const std::string& description, const std::string& place = "",
                                 const std::string& kind = "observation") {
    engine::Event e;
    e.created_at = at;
    e.location = engine::Vec3{x, y, 0.0};
    e.description = description;
    e.place = place;
    e.kind = kind;
    return e;
  }

  TempDir dir_;
  engine::EngineLimits limits_;
  std::unique_ptr<engine::Engine> engine_;
};

}  // namespace ella::testing
