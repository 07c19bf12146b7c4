#pragma once

// A real memory server (ServerTest) and a real simulator server (ella-sim's Simulation behind
// its gRPC service) on loopback ports, and Ella agents started against both.
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "ella/agent/agent.h"
#include "ella/agent/rules_backbone.h"
#include "server_fixture.h"
#include "sim_service.h"
#include "simulation.h"

namespace ella::agent::testing {

class CommunityTest : public ::ella::testing::ServerTest {
 protected:
  void TearDown() override {
    agents_.clear();
    if (sim_server_) sim_server_->Shutdown();
  }

  /// Serves `town`; every agent's step waits for all the others (no deadline).
  void StartSimulator(sim::Town town) {
    sim::Simulation::Config config;
    config.lockstep.step_deadline = absl::ZeroDuration();
    simulation_ = std::make_unique<sim::Simulation>(std::move(town), config);
    absl::StatusOr<std::unique_ptr<sim::SimServer>> served =
        sim::SimServer::Start(simulation_.get(), "127.0.0.1:0");
    ASSERT_TRUE(served.ok()) << served.status();
    sim_server_ = *std::move(served);
  }

  AgentConfig ConfigFor(const std::string& name) const {
    AgentConfig c;
    c.name = name;
    c.sim_target = absl::StrCat("127.0.0.1:", sim_server_->port());
    c.memory_target = server_->address();
    c.camera_width = 64;  // small frames keep the tests quick; the benchmark uses 128 and 512
    c.camera_height = 64;
    c.give_up_after = absl::Seconds(1);
    return c;
  }

  Agent* Join(const AgentConfig& config) {
    absl::StatusOr<std::unique_ptr<Agent>> agent = Agent::Start(config, MakeRulesBackbone());
    EXPECT_TRUE(agent.ok()) << agent.status();
    if (!agent.ok()) return nullptr;
    agents_.push_back(*std::move(agent));
    return agents_.back().get();
  }

  /// Every joined agent runs `steps` steps, each on its own thread (the simulator advances
  /// when all have acted).
  void RunAll(int64_t steps) {
    std::vector<std::thread> threads;
    std::vector<absl::Status> results(agents_.size());
    for (size_t i = 0; i < agents_.size(); ++i) {
      threads.emplace_back([&, i] { results[i] = agents_[i]->Run(steps); });
    }
    for (std::thread& t : threads) t.join();
    for (const absl::Status& s : results) EXPECT_TRUE(s.ok()) << s;
  }

  /// Waits until every agent's writes are on the memory server.
  void FlushAll() {
    for (auto& agent : agents_) EXPECT_TRUE(agent->Flush().ok());
  }

  std::unique_ptr<sim::Simulation> simulation_;
  std::unique_ptr<sim::SimServer> sim_server_;
  std::vector<std::unique_ptr<Agent>> agents_;
};

}  // namespace ella::agent::testing
