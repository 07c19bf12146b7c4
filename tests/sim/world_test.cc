#include "world.h"

#include <cmath>

#include "gtest/gtest.h"
#include "sim_test_towns.h"

namespace ella::sim {
namespace {

using testing::kAnn;
using testing::kBob;

Action Move(double m) { return MakeAction(ActionKind::kMoveForward, m); }
Action Named(ActionKind kind, std::string text, int hand = 0) {
  Action a = MakeAction(kind);
  a.text = std::move(text);
  a.hand = hand;
  return a;
}
Action Say(std::string text, double range = 0) {
  Action a = Named(ActionKind::kConverse, std::move(text));
  a.amount = range;
  return a;
}

// Steps the world with `action` for `agent` and nothing for the others.
void Do(World& world, int agent, const Action& action) {
  std::vector<Action> actions(world.agents().size());
  actions[agent] = action;
  world.Step(actions);
}

TEST(WorldTest, CharactersStartOutsideTheirResidenceFacingAway) {
  World world(testing::TinyTown(), WorldConfig{});
  const Agent& bob = world.agents()[kBob];
  EXPECT_DOUBLE_EQ(bob.position.x, 65);
  EXPECT_DOUBLE_EQ(bob.position.y, 41);
  EXPECT_DOUBLE_EQ(bob.yaw_deg, 90);
  EXPECT_EQ(bob.place, -1);
  EXPECT_EQ(bob.cash, 100);
  EXPECT_NE(world.agents()[kAnn].position.x, bob.position.x);  // housemates side by side
}

TEST(WorldTest, WalkingTakesOneSecondPerMetreAndReportsProgress) {
  World world(testing::TinyTown(), WorldConfig{});
  Do(world, kBob, Move(2.5));
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kOngoing);
  EXPECT_NEAR(world.agents()[kBob].position.y, 42, 1e-9);
  Do(world, kBob, Action{});  // no action: the motion goes on
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kOngoing);
  Do(world, kBob, Action{});
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kSuccess);
  EXPECT_NEAR(world.agents()[kBob].position.y, 43.5, 1e-9);
  Do(world, kBob, Action{});
  EXPECT_NEAR(world.agents()[kBob].position.y, 43.5, 1e-9);
  EXPECT_EQ(world.steps(), 4);
  EXPECT_EQ(World::FormatTime(world.Now()), "2024-06-03T08:00:04");
}

TEST(WorldTest, AnyNewActionCancelsTheMotionUnderWay) {
  World world(testing::TinyTown(), WorldConfig{});
  Do(world, kBob, Move(5));
  Do(world, kBob, MakeAction(ActionKind::kTurnLeft, 90));
  EXPECT_DOUBLE_EQ(world.agents()[kBob].yaw_deg, 180);
  Do(world, kBob, Action{});
  EXPECT_NEAR(world.agents()[kBob].position.y, 42, 1e-9);
  EXPECT_NEAR(world.agents()[kBob].position.x, 65, 1e-9);
  Do(world, kBob, MakeAction(ActionKind::kTurnRight, 270));
  EXPECT_DOUBLE_EQ(world.agents()[kBob].yaw_deg, 270);
}

TEST(WorldTest, WallsStopAgentsWithCollide) {
  World world(testing::TinyTown(), WorldConfig{});
  ASSERT_TRUE(world.Teleport(kBob, {30, 50}, 180).ok());
  Do(world, kBob, Move(10));
  for (int i = 0; i < 6; ++i) Do(world, kBob, Action{});
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kOngoing);
  Do(world, kBob, Action{});  // the eighth metre meets the wall at x = 22 (+ 0.3 m body)
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kCollide);
  EXPECT_GE(world.agents()[kBob].position.x, 22.3 - 1e-9);
  EXPECT_LT(world.agents()[kBob].position.x, 22.36);
  Do(world, kBob, Action{});  // a collision ends the motion
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kSuccess);
  EXPECT_FALSE(world.Teleport(kBob, {21, 50}, 0).ok());  // inside the wall
  ASSERT_TRUE(world.Teleport(kBob, {0.5, 50}, 180).ok());
  Do(world, kBob, Move(1));
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kCollide);  // the town's edge
}

TEST(WorldTest, PlacesAreEnteredOnlyNearTheirEntrance) {
  World world(testing::TinyTown(), WorldConfig{});
  ASSERT_TRUE(world.Teleport(kBob, {45, 40}, 90).ok());
  EXPECT_TRUE(world.AccessiblePlaces(kBob).empty());
  Do(world, kBob, Named(ActionKind::kEnter, "Corner Market"));
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kFail);
  EXPECT_NE(world.agents()[kBob].explanation.find("not accessible"), std::string::npos);
  Do(world, kBob, Named(ActionKind::kEnter, "Nowhere"));
  EXPECT_NE(world.agents()[kBob].explanation.find("no place named"), std::string::npos);

  ASSERT_TRUE(world.Teleport(kBob, {45, 55}, 90).ok());
  EXPECT_EQ(world.AccessiblePlaces(kBob), std::vector<int>{0});
  Do(world, kBob, Named(ActionKind::kEnter, "Corner Market"));
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kSuccess);
  EXPECT_EQ(world.agents()[kBob].place, 0);
  EXPECT_TRUE(world.town().buildings[0].footprint.Contains(world.agents()[kBob].position));
  EXPECT_EQ(world.CurrentBuilding(kBob), 0);
  Do(world, kBob, Move(1));
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kFail);
  EXPECT_NE(world.agents()[kBob].explanation.find("exit first"), std::string::npos);
  Do(world, kBob, MakeAction(ActionKind::kExit));
  EXPECT_EQ(world.agents()[kBob].place, -1);
  EXPECT_DOUBLE_EQ(world.agents()[kBob].position.y, 59);
  EXPECT_DOUBLE_EQ(world.agents()[kBob].yaw_deg, 270);  // facing the street
  Do(world, kBob, MakeAction(ActionKind::kExit));
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kFail);
}

TEST(WorldTest, BuyingCostsCashAndStockWhilePickingUpIsFree) {
  World world(testing::TinyTown(), WorldConfig{});
  for (int a : {kAnn, kBob}) {
    ASSERT_TRUE(world.Teleport(a, {44.0 + a, 55}, 90).ok());
    Do(world, a, Named(ActionKind::kEnter, "Corner Market"));
  }
  Do(world, kAnn, Named(ActionKind::kPick, "cake", 0));
  EXPECT_EQ(world.agents()[kAnn].cash, 5);
  Do(world, kAnn, Named(ActionKind::kPick, "tea", 0));
  EXPECT_NE(world.agents()[kAnn].explanation.find("holds cake"), std::string::npos);
  Do(world, kAnn, Named(ActionKind::kPick, "cake", 1));
  EXPECT_NE(world.agents()[kAnn].explanation.find("costs 10.00; cash is 5.00"), std::string::npos);
  Do(world, kAnn, Named(ActionKind::kPick, "tea", 1));
  EXPECT_EQ(world.agents()[kAnn].cash, 2);
  Do(world, kAnn, Named(ActionKind::kPick, "bread", 1));
  EXPECT_EQ(world.agents()[kAnn].status, ActionStatus::kFail);

  Do(world, kBob, Named(ActionKind::kPick, "cake", 0));  // the last cake
  EXPECT_EQ(world.agents()[kBob].cash, 90);
  Do(world, kBob, Named(ActionKind::kPick, "cake", 1));
  EXPECT_NE(world.agents()[kBob].explanation.find("sold out"), std::string::npos);
  Do(world, kBob, Named(ActionKind::kPut, "", 0));
  ASSERT_EQ(world.items().size(), 1u);
  EXPECT_EQ(world.items()[0].place, 0);
  Do(world, kBob, Named(ActionKind::kPut, "", 0));
  EXPECT_NE(world.agents()[kBob].explanation.find("empty"), std::string::npos);
  Do(world, kBob, Named(ActionKind::kPick, "cake", 1));  // the one lying here: free
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kSuccess);
  EXPECT_EQ(world.agents()[kBob].cash, 90);
  EXPECT_TRUE(world.items().empty());

  // Outdoors: dropped in front, picked up within reach only.
  Do(world, kBob, MakeAction(ActionKind::kExit));
  Do(world, kBob, Named(ActionKind::kPut, "", 1));
  ASSERT_EQ(world.items().size(), 1u);
  EXPECT_EQ(world.items()[0].place, -1);
  ASSERT_TRUE(world.Teleport(kBob, {45, 52}, 90).ok());
  Do(world, kBob, Named(ActionKind::kPick, "cake", 0));
  EXPECT_NE(world.agents()[kBob].explanation.find("within reach"), std::string::npos);
  ASSERT_TRUE(world.Teleport(kBob, {45, 57.5}, 90).ok());
  Do(world, kBob, Named(ActionKind::kPick, "cake", 0));
  EXPECT_EQ(world.agents()[kBob].hands[0].name, "cake");

  world.Reset();  // stock and cash come back
  EXPECT_EQ(world.agents()[kAnn].cash, 15);
  EXPECT_TRUE(world.items().empty());
}

TEST(WorldTest, SpeechReachesOnlyListenersInRangeAndInTheSameSpace) {
  World world(testing::TinyTown(), WorldConfig{});
  ASSERT_TRUE(world.Teleport(kAnn, {50, 50}, 0).ok());
  ASSERT_TRUE(world.Teleport(kBob, {59, 50}, 0).ok());
  Do(world, kAnn, Say("hello"));
  ASSERT_EQ(world.agents()[kBob].heard.size(), 1u);
  EXPECT_EQ(world.agents()[kBob].heard[0].content, "hello");
  EXPECT_EQ(world.agents()[kBob].heard[0].speaker, kAnn);
  EXPECT_DOUBLE_EQ(world.agents()[kBob].heard[0].position.x, 50);
  EXPECT_TRUE(world.agents()[kAnn].heard.empty());
  ASSERT_EQ(world.utterances().size(), 1u);
  EXPECT_EQ(world.utterances()[0].listeners, std::vector<int>{kBob});

  ASSERT_TRUE(world.Teleport(kBob, {61, 50}, 0).ok());  // 11 m: out of the default 10 m
  Do(world, kAnn, Say("hello?"));
  EXPECT_TRUE(world.agents()[kBob].heard.empty());
  EXPECT_EQ(world.utterances().size(), 1u);  // nobody heard it
  Do(world, kAnn, Say("HELLO", 20));
  EXPECT_EQ(world.agents()[kBob].heard.size(), 1u);

  ASSERT_TRUE(world.Teleport(kAnn, {45, 56}, 90).ok());
  ASSERT_TRUE(world.Teleport(kBob, {46, 56}, 90).ok());
  Do(world, kAnn, Named(ActionKind::kEnter, "Corner Market"));
  Do(world, kAnn, Say("anyone outside?", 50));
  EXPECT_TRUE(world.agents()[kBob].heard.empty());  // walls keep speech in
}

TEST(WorldTest, MalformedActionsFailWithTheFieldNamed) {
  WorldConfig config;
  EXPECT_NE(ValidateAction(Move(NAN), config).message().find("distance_m"), std::string::npos);
  EXPECT_FALSE(ValidateAction(Move(0), config).ok());
  EXPECT_FALSE(ValidateAction(Move(1000), config).ok());
  EXPECT_NE(
      ValidateAction(MakeAction(ActionKind::kTurnLeft, INFINITY), config).message().find("degrees"),
      std::string::npos);
  EXPECT_NE(ValidateAction(Named(ActionKind::kPut, "", 2), config).message().find("hand"),
            std::string::npos);
  EXPECT_FALSE(ValidateAction(Say(""), config).ok());
  EXPECT_FALSE(ValidateAction(Say(std::string(3000, 'a')), config).ok());
  EXPECT_NE(ValidateAction(Say("hi", 500), config).message().find("range_m"), std::string::npos);
  EXPECT_TRUE(ValidateAction(Say("hi", 50), config).ok());

  World world(testing::TinyTown(), config);
  Do(world, kBob, Move(NAN));  // a world stepped directly fails the action, never crashes
  EXPECT_EQ(world.agents()[kBob].status, ActionStatus::kFail);
  EXPECT_DOUBLE_EQ(world.agents()[kBob].position.y, 41);
}

TEST(WorldTest, SameActionsGiveTheSameStates) {
  auto run = [] {
    World world(testing::TinyTown(), WorldConfig{});
    for (int i = 0; i < 40; ++i) {
      std::vector<Action> actions{Move(1.7),
                                  i % 7 == 0 ? MakeAction(ActionKind::kTurnLeft, 33) : Move(0.6)};
      world.Step(actions);
    }
    return world.agents();
  };
  const std::vector<Agent> a = run(), b = run();
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].position.x, b[i].position.x);
    EXPECT_EQ(a[i].position.y, b[i].position.y);
    EXPECT_EQ(a[i].yaw_deg, b[i].yaw_deg);
  }
}

}  // namespace
}  // namespace ella::sim
