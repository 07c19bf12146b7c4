#include "world_state.h"

#include <cmath>
#include <filesystem>

#include "gtest/gtest.h"
#include "sim_test_towns.h"
#include "simulation.h"

namespace ella::sim {
namespace {

using testing::kAnn;
using testing::kBob;

Action Named(ActionKind kind, std::string text, int hand = 0) {
  Action a = MakeAction(kind);
  a.text = std::move(text);
  a.hand = hand;
  return a;
}

void Do(World& world, int agent, const Action& action) {
  std::vector<Action> actions(world.agents().size());
  actions[agent] = action;
  world.Step(actions);
}

// Ann buys cake and tea and leaves the cake lying in the store, Bob speaks to her and is left
// half way through a walk; the night is skipped.
void LiveADay(World& world) {
  for (int a : {kAnn, kBob}) {
    ASSERT_TRUE(world.Teleport(a, {44.0 + a, 55}, 90).ok());
    Do(world, a, Named(ActionKind::kEnter, "Corner Market"));
  }
  Do(world, kAnn, Named(ActionKind::kPick, "cake", 0));
  Do(world, kAnn, Named(ActionKind::kPick, "tea", 1));
  Do(world, kAnn, Named(ActionKind::kPut, "", 0));
  Do(world, kBob, Named(ActionKind::kConverse, "Good cake here?"));
  Do(world, kBob, MakeAction(ActionKind::kExit));
  Do(world, kBob, MakeAction(ActionKind::kMoveForward, 3.5));
  world.SkipClockTo(world.Now() + absl::Hours(15));
}

std::string StateOf(const World& world) { return WorldStateToJson(world.State()); }

TEST(WorldStateTest, ARestoredWorldGoesOnExactlyAsTheOriginal) {
  World original(testing::TinyTown(), WorldConfig{});
  LiveADay(original);
  const WorldState saved = original.State();
  ASSERT_EQ(saved.items.size(), 1u);
  ASSERT_EQ(saved.utterances.size(), 1u);
  ASSERT_GT(saved.agents[kBob].pending_forward_m, 0);

  absl::StatusOr<WorldState> parsed =
      WorldStateFromJson(WorldStateToJson(saved), testing::TinyTown());
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  World restored(testing::TinyTown(), WorldConfig{});
  ASSERT_TRUE(restored.Restore(*parsed).ok());
  EXPECT_EQ(StateOf(restored), StateOf(original));
  EXPECT_EQ(restored.Now(), original.Now());

  // The same actions from here give the same worlds: the walk under way goes on, the stock
  // sold stays sold, the lying cake is picked up for free.
  for (World* w : {&original, &restored}) {
    Do(*w, kBob, Action{});
    Do(*w, kAnn, Named(ActionKind::kPick, "cake", 0));
    Do(*w, kAnn, Named(ActionKind::kPick, "cake", 0));
  }
  EXPECT_EQ(StateOf(restored), StateOf(original));
  EXPECT_EQ(restored.agents()[kAnn].hands[0].name, "cake");
  EXPECT_EQ(restored.agents()[kAnn].cash, 2);  // 15 - cake 10 - tea 3; the second cake was free
  EXPECT_EQ(restored.steps(), saved.steps + 3);
}

TEST(WorldStateTest, AStateThatDoesNotFitTheTownIsRefusedWithTheFieldNamed) {
  World world(testing::TinyTown(), WorldConfig{});
  LiveADay(world);
  const WorldState good = world.State();
  const auto refused = [&](WorldState s, const std::string& field) {
    const std::string before = StateOf(world);
    const absl::Status restored = world.Restore(s);
    EXPECT_EQ(restored.code(), absl::StatusCode::kInvalidArgument) << field;
    EXPECT_NE(restored.message().find(field), std::string::npos) << restored;
    EXPECT_EQ(StateOf(world), before) << "a refused state changed the world";
    absl::StatusOr<WorldState> parsed = WorldStateFromJson(WorldStateToJson(s), world.town());
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument) << field;
  };
  WorldState s = good;
  s.agents.pop_back();
  refused(s, "agents");
  s = good;
  s.agents[kAnn].place = 7;
  refused(s, "agents[0].place");
  s = good;
  s.agents[kBob].cash = INFINITY;
  refused(s, "agents[1]");
  s = good;
  s.stock[0].push_back(3);
  refused(s, "stock[0]");
  s = good;
  s.items[0].id = s.next_item_id;
  refused(s, "items[0].id");
  s = good;
  s.utterances[0].listeners.push_back(9);
  refused(s, "utterances[0]");
  s = good;
  s.steps = -1;
  refused(s, "steps");

  for (const char* text : {"", "[]", "{\"steps\": 3}", "{\"steps\": \"x\"}"}) {
    EXPECT_EQ(WorldStateFromJson(text, world.town()).status().code(),
              absl::StatusCode::kInvalidArgument)
        << text;
  }
}

TEST(WorldStateTest, ASimulationBeginsFromItsInitialStateAndResetsBackToIt) {
  World lived(testing::TinyTown(), WorldConfig{});
  LiveADay(lived);
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / "world_state_test.json").string();
  ASSERT_TRUE(SaveWorldState(lived.State(), path).ok());
  absl::StatusOr<WorldState> loaded = LoadWorldState(path, testing::TinyTown());
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(LoadWorldState(path + ".missing", testing::TinyTown()).status().code(),
            absl::StatusCode::kNotFound);

  Simulation::Config config;
  config.initial_state = *loaded;
  Simulation simulation(testing::TinyTown(), config);
  ASSERT_TRUE(simulation.status().ok()) << simulation.status();
  const auto state = [&] { return simulation.Read([](const World& w) { return StateOf(w); }); };
  EXPECT_EQ(state(), StateOf(lived));
  EXPECT_EQ(simulation.Reset(), lived.steps());
  EXPECT_EQ(state(), StateOf(lived));

  const std::string saved_again = path + ".again";
  ASSERT_TRUE(simulation.SaveState(saved_again).ok());
  absl::StatusOr<WorldState> again = LoadWorldState(saved_again, testing::TinyTown());
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(WorldStateToJson(*again), StateOf(lived));

  config.initial_state->agents.clear();
  Simulation refused(testing::TinyTown(), config);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace ella::sim
