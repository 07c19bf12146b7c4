// ella-community with an OpenAI-compatible backbone: every agent process it starts asks the
// endpoint given (a real HTTP server on loopback playing a recorded model), and the run says so.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "fake_chat_server.h"
#include "temp_dir.h"

namespace ella::agent {
namespace {

TEST(CommunityBackboneTest, EveryAgentAsksTheEndpointGiven) {
  testing::FakeChatServer model;
  model.Play(testing::FakeChatServer::LoadRecording(ELLA_AGENT_TEST_DATA "/recorded_model.jsonl"));
  ella::testing::TempDir dir;
  const std::string out = dir.Sub("community");
  // A few simulated minutes: each agent plans its day (one chat call) at its first step.
  const std::string command = std::string(ELLA_COMMUNITY_BIN) + " --out " + out +
                              " --preset dense_grid --agents 4 --groups 2 --size 200"
                              " --hours 0.02 --evaluation none --width 64 --height 64"
                              " --backbone openai --llm-url " +
                              model.base_url() + " --llm-model recorded-model > " +
                              dir.Sub("log.txt") + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << std::ifstream(dir.Sub("log.txt")).rdbuf();

  const std::vector<nlohmann::json> requests = model.requests();
  ASSERT_GE(requests.size(), 4u);
  for (const nlohmann::json& r : requests) EXPECT_EQ(r.value("model", ""), "recorded-model");

  std::ifstream report_file(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report.value("backbone", ""), "openai recorded-model at " + model.base_url());
  ASSERT_EQ(report["agents"].size(), 4u);
  size_t traces = 0;
  for (const auto& entry : std::filesystem::directory_iterator(out + "/agents")) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 10 && name.substr(name.size() - 10) == ".llm.jsonl") {
      traces += std::filesystem::file_size(entry.path()) > 0;
    }
  }
  EXPECT_EQ(traces, 4u);
}

}  // namespace
}  // namespace ella::agent
