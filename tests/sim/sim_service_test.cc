// The Simulator protocol over loopback gRPC: lockstep with several clients, deadlines, errors.
#include "sim_service.h"

#include <latch>
#include <map>
#include <thread>

#include "gtest/gtest.h"
#include "sim_test_towns.h"
#include "town_generator.h"

namespace ella::sim {
namespace {

class SimServiceTest : public ::testing::Test {
 protected:
  void StartWith(Town town, absl::Duration deadline) {
    Simulation::Config config;
    config.lockstep.step_deadline = deadline;
    simulation_ = std::make_unique<Simulation>(std::move(town), config);
    auto server = SimServer::Start(simulation_.get(), "127.0.0.1:0");
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
  }
  void TearDown() override {
    if (server_) server_->Shutdown();
  }
  std::unique_ptr<v1::Simulator::Stub> Stub() {
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(64 << 20);
    return v1::Simulator::NewStub(grpc::CreateCustomChannel(
        "127.0.0.1:" + std::to_string(server_->port()), grpc::InsecureChannelCredentials(), args));
  }
  static grpc::Status Join(v1::Simulator::Stub& stub, const std::string& name,
                           v1::JoinResponse* out, int size = 32) {
    v1::JoinRequest request;
    request.set_agent_name(name);
    request.mutable_camera()->set_width(size);
    request.mutable_camera()->set_height(size);
    request.mutable_camera()->set_rgb(true);
    request.mutable_camera()->set_depth(true);
    request.mutable_camera()->set_segmentation(true);
    grpc::ClientContext context;
    return stub.Join(&context, request, out);
  }
  static grpc::Status Step(v1::Simulator::Stub& stub, const std::string& name,
                           const v1::Action& action, v1::StepResponse* out) {
    v1::StepRequest request;
    request.set_agent_name(name);
    *request.mutable_action() = action;
    grpc::ClientContext context;
    return stub.Step(&context, request, out);
  }
  static v1::Action Forward(double m) {
    v1::Action a;
    a.mutable_move_forward()->set_distance_m(m);
    return a;
  }

  std::unique_ptr<Simulation> simulation_;
  std::unique_ptr<SimServer> server_;
};

TEST_F(SimServiceTest, SeveralClientsAdvanceInLockstep) {
  GeneratorConfig g;
  g.agents = 4;
  g.groups = 2;
  g.size_m = 250;
  StartWith(*GenerateTown(g), absl::ZeroDuration());
  const Town& town = simulation_->Read([](const World& w) -> const Town& { return w.town(); });
  constexpr int kSteps = 15;
  std::vector<std::vector<int64_t>> seen(town.characters.size());
  std::vector<std::thread> clients;
  std::atomic<int> errors{0};
  std::latch all_joined(static_cast<std::ptrdiff_t>(town.characters.size()));
  for (size_t a = 0; a < town.characters.size(); ++a)
    clients.emplace_back([&, a] {
      auto stub = Stub();
      v1::JoinResponse joined;
      const bool in = Join(*stub, town.characters[a].name, &joined).ok();
      // Nobody steps before everyone has joined: a client that finished its steps early would
      // stay joined and hold the others forever (no deadline).
      all_joined.arrive_and_wait();
      if (!in) return void(++errors);
      if (joined.observation().rgb().size() != 32u * 32 * 3 ||
          joined.observation().depth().size() != 32u * 32 * 4 ||
          joined.character().name() != town.characters[a].name)
        ++errors;
      for (int s = 0; s < kSteps; ++s) {
        v1::StepResponse response;
        if (!Step(*stub, town.characters[a].name, Forward(0.5), &response).ok())
          return void(++errors);
        seen[a].push_back(response.observation().steps());
      }
    });
  for (std::thread& t : clients) t.join();
  ASSERT_EQ(errors.load(), 0);
  // Nobody ran ahead: with no deadline every client saw every step, in order.
  for (const auto& steps : seen) {
    ASSERT_EQ(steps.size(), static_cast<size_t>(kSteps));
    for (int s = 0; s < kSteps; ++s) EXPECT_EQ(steps[s], s + 1);
  }
  auto stub = Stub();
  v1::WorldState state;
  grpc::ClientContext context;
  ASSERT_TRUE(stub->Observe(&context, v1::ObserveRequest(), &state).ok());
  EXPECT_EQ(state.steps(), kSteps);
  EXPECT_EQ(state.agents_size(), 4);
}

TEST_F(SimServiceTest, ASecondServerOnATakenPortFailsToStart) {
  StartWith(testing::TinyTown(), absl::ZeroDuration());
  Simulation other(testing::TinyTown(), Simulation::Config{});
  const std::string taken = "127.0.0.1:" + std::to_string(server_->port());
  const absl::Status second = SimServer::Start(&other, taken).status();
  EXPECT_EQ(second.code(), absl::StatusCode::kUnavailable) << second;
  EXPECT_NE(second.message().find(taken), std::string::npos) << second;
}

TEST_F(SimServiceTest, TheDeadlineAdvancesTheWorldWithoutLateAgents) {
  StartWith(testing::TinyTown(), absl::Milliseconds(50));
  auto stub = Stub();
  v1::JoinResponse joined;
  ASSERT_TRUE(Join(*stub, "Ann", &joined).ok());
  ASSERT_TRUE(Join(*stub, "Bob", &joined).ok());
  v1::StepResponse response;
  ASSERT_TRUE(Step(*stub, "Ann", Forward(1), &response).ok());  // Bob never acts
  EXPECT_EQ(response.observation().steps(), 1);
  ASSERT_TRUE(Step(*stub, "Ann", Forward(1), &response).ok());
  EXPECT_EQ(response.observation().steps(), 2);
  // Leaving takes Bob out of the lockstep.
  v1::LeaveRequest leave;
  leave.set_agent_name("Bob");
  grpc::ClientContext leave_context;
  v1::LeaveResponse left;
  ASSERT_TRUE(stub->Leave(&leave_context, leave, &left).ok());

  // Observe tells who is in the lockstep: Ann still is, Bob has left.
  v1::WorldState state;
  grpc::ClientContext observe_context;
  ASSERT_TRUE(stub->Observe(&observe_context, v1::ObserveRequest(), &state).ok());
  std::map<std::string, bool> joined_by_name;
  for (const v1::AgentState& agent : state.agents()) joined_by_name[agent.name()] = agent.joined();
  EXPECT_TRUE(joined_by_name.at("Ann"));
  EXPECT_FALSE(joined_by_name.at("Bob"));
}

TEST_F(SimServiceTest, ShutdownReleasesClientsWaitingForOthers) {
  StartWith(testing::TinyTown(), absl::ZeroDuration());  // wait for everyone, forever
  auto stub = Stub();
  v1::JoinResponse joined;
  ASSERT_TRUE(Join(*stub, "Ann", &joined).ok());
  ASSERT_TRUE(Join(*stub, "Bob", &joined).ok());
  std::thread ann([&] {
    v1::StepResponse response;
    Step(*stub, "Ann", Forward(1), &response);  // Bob never acts
  });
  while (simulation_->PendingActions() == 0) std::this_thread::yield();  // Ann is waiting
  server_->Shutdown();
  ann.join();  // returns (with or without a step) instead of holding the shutdown
  server_.reset();
}

TEST_F(SimServiceTest, SpeechArrivesAsEventsWithTheSpeakersName) {
  StartWith(testing::TinyTown(), absl::ZeroDuration());
  auto ann = Stub(), bob = Stub();
  v1::JoinResponse joined;
  ASSERT_TRUE(Join(*ann, "Ann", &joined).ok());
  ASSERT_TRUE(Join(*bob, "Bob", &joined).ok());
  v1::StepResponse bob_response;
  std::thread bob_thread([&] { ASSERT_TRUE(Step(*bob, "Bob", v1::Action(), &bob_response).ok()); });
  v1::Action say;
  say.mutable_converse()->set_message("morning, Bob");
  v1::StepResponse ann_response;
  ASSERT_TRUE(Step(*ann, "Ann", say, &ann_response).ok());
  bob_thread.join();
  ASSERT_EQ(bob_response.observation().events_size(), 1);
  EXPECT_EQ(bob_response.observation().events(0).speaker(), "Ann");
  EXPECT_EQ(bob_response.observation().events(0).content(), "morning, Bob");
  EXPECT_EQ(bob_response.observation().events(0).time(), "2024-06-03T08:00:00");
  EXPECT_EQ(ann_response.observation().events_size(), 0);
  EXPECT_EQ(ann_response.observation().current_time(), "2024-06-03T08:00:01");
}

TEST_F(SimServiceTest, BadRequestsGetClearStatuses) {
  StartWith(testing::TinyTown(), absl::Milliseconds(20));
  auto stub = Stub();
  v1::JoinResponse joined;
  EXPECT_EQ(Join(*stub, "Zed", &joined).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(Join(*stub, "", &joined).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  grpc::Status huge = Join(*stub, "Ann", &joined, 5000);
  EXPECT_EQ(huge.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(huge.error_message().find("camera.width"), std::string::npos);
  v1::StepResponse response;
  EXPECT_EQ(Step(*stub, "Ann", Forward(1), &response).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  ASSERT_TRUE(Join(*stub, "Ann", &joined).ok());
  EXPECT_EQ(Join(*stub, "Ann", &joined).error_code(), grpc::StatusCode::ALREADY_EXISTS);
  grpc::Status nan = Step(*stub, "Ann", Forward(NAN), &response);
  EXPECT_EQ(nan.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(nan.error_message().find("distance_m"), std::string::npos);
  v1::Action put;
  put.mutable_put()->set_hand(7);
  EXPECT_EQ(Step(*stub, "Ann", put, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // Well-formed but impossible: a FAIL status with the reason, and the world goes on.
  v1::Action enter;
  enter.mutable_enter()->set_place("Corner Market");
  ASSERT_TRUE(Step(*stub, "Ann", enter, &response).ok());
  EXPECT_EQ(response.observation().action_status(), v1::FAIL);
  EXPECT_NE(response.observation().action_explanation().find("not accessible"), std::string::npos);
  EXPECT_EQ(response.observation().steps(), 1);
}

TEST_F(SimServiceTest, GoalsTownAndResetForEvaluations) {
  StartWith(testing::TinyTown(), absl::Milliseconds(20));
  auto stub = Stub();
  v1::SetCommunityGoalRequest goal;
  goal.set_agent_name("Bob");
  goal.set_community_goal("Throw a party at Corner Market at noon.");
  v1::Character character;
  grpc::ClientContext goal_context;
  ASSERT_TRUE(stub->SetCommunityGoal(&goal_context, goal, &character).ok());
  EXPECT_EQ(character.community_goal(), goal.community_goal());
  v1::GetCharacterRequest get;
  get.set_agent_name("Bob");
  grpc::ClientContext get_context;
  ASSERT_TRUE(stub->GetCharacter(&get_context, get, &character).ok());
  EXPECT_EQ(character.community_goal(), goal.community_goal());
  EXPECT_EQ(character.residence(), "Elm House");
  goal.set_community_goal(std::string(5000, 'x'));
  grpc::ClientContext long_context;
  EXPECT_EQ(stub->SetCommunityGoal(&long_context, goal, &character).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);

  v1::GetTownResponse town;
  grpc::ClientContext town_context;
  ASSERT_TRUE(stub->GetTown(&town_context, v1::GetTownRequest(), &town).ok());
  EXPECT_EQ(town.town_json(), TownToJson(testing::TinyTown()));

  v1::JoinRequest plain;  // no camera: the defaults, every image
  plain.set_agent_name("Ann");
  v1::JoinResponse joined;
  grpc::ClientContext join_context;
  ASSERT_TRUE(stub->Join(&join_context, plain, &joined).ok());
  EXPECT_EQ(joined.observation().rgb().size(), 128u * 128 * 3);
  EXPECT_EQ(joined.observation().segmentation().size(), 128u * 128 * 4);
  v1::StepResponse response;
  ASSERT_TRUE(Step(*stub, "Ann", Forward(1), &response).ok());
  v1::ResetResponse reset;
  grpc::ClientContext reset_context;
  ASSERT_TRUE(stub->Reset(&reset_context, v1::ResetRequest(), &reset).ok());
  EXPECT_EQ(reset.steps(), 0);
  grpc::ClientContext after_context;
  ASSERT_TRUE(stub->GetCharacter(&after_context, get, &character).ok());
  EXPECT_TRUE(character.community_goal().empty());              // the town's goal again
  ASSERT_TRUE(Step(*stub, "Ann", Forward(1), &response).ok());  // Ann is still joined
  EXPECT_EQ(response.observation().steps(), 1);
}

}  // namespace
}  // namespace ella::sim
