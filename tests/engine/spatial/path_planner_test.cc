// A* on the occupancy map (paper appendix), through the engine.
#include <gtest/gtest.h>

#include <cmath>

#include "engine_fixture.h"
#include "spatial_helpers.h"

namespace ella::engine {
namespace {

using testing::ColumnsDelta;

class PathPlannerTest : public testing::EngineTest {
 protected:
  void SetUp() override {
    EngineTest::SetUp();
    CreateAgent("ann");
  }
  void Add(const perception::VoxelDelta& delta) {
    ASSERT_TRUE(engine_->spatial().IntegrateVoxels("ann", "", delta).ok());
  }
  PathResult Plan(Vec2 start, Rect2 goal, std::vector<Vec2> previous = {}) {
    PathQuery q;
    q.start = start;
    q.goal = goal;
    q.previous_path = std::move(previous);
    absl::StatusOr<PathResult> r = engine_->spatial().PlanPath("ann", q);
    EXPECT_TRUE(r.ok()) << r.status();
    return r.ok() ? *r : PathResult{};
  }
  /// Samples every segment finely and returns the worst cell state met after the start.
  CellState WorstStateAlong(const PathResult& path) {
    CellState worst = CellState::kUnknown;
    for (size_t i = 0; i + 1 < path.waypoints.size(); ++i) {
      const Vec3 a = path.waypoints[i], b = path.waypoints[i + 1];
      for (int s = 1; s <= 100; ++s) {
        const double f = s / 100.0;
        const double x = a.x + f * (b.x - a.x), y = a.y + f * (b.y - a.y);
        const OccupancyWindow w = *engine_->spatial().Occupancy("ann", "", Rect2{x, y, x, y}, 1);
        worst = std::max(worst, w.cells[0]);
      }
    }
    return worst;
  }
};

TEST_F(PathPlannerTest, AvoidsObstaclesThroughTheGap) {
  Add(ColumnsDelta(0, 0, 20, 20, 0));
  Add(ColumnsDelta(10, 0, 10.5, 8, 3));    // a wall across the field...
  Add(ColumnsDelta(10, 12, 10.5, 20, 3));  // ...with a 4 m gap at y in [8, 12)
  const PathResult p = Plan({2, 2}, {18, 2, 18, 2});
  ASSERT_TRUE(p.found);
  EXPECT_NE(WorstStateAlong(p), CellState::kObstacle);
  bool through_gap = false;
  for (size_t i = 0; i + 1 < p.waypoints.size(); ++i) {
    const Vec3 a = p.waypoints[i], b = p.waypoints[i + 1];
    if ((a.x - 10.25) * (b.x - 10.25) <= 0) {
      const double y = a.y + (10.25 - a.x) / (b.x - a.x + 1e-12) * (b.y - a.y);
      through_gap = y > 8 && y < 12;
    }
  }
  EXPECT_TRUE(through_gap);
  EXPECT_GT(p.length_m, 16.0);  // longer than the straight line
  EXPECT_GT(p.expanded, 0u);
}

TEST_F(PathPlannerTest, PrefersKnownCellsOverUnknownOnes) {
  // A known U-shaped corridor around an unknown square; straight across is unknown.
  Add(ColumnsDelta(0, 0, 30, 3, 0));
  Add(ColumnsDelta(0, 3, 3, 10, 0));
  Add(ColumnsDelta(27, 3, 30, 10, 0));
  const PathResult p = Plan({1.5, 9.5}, {28.5, 9.5, 28.5, 9.5});
  ASSERT_TRUE(p.found);
  double min_y = 1e9;
  for (const Vec3& w : p.waypoints) min_y = std::min(min_y, w.y);
  EXPECT_LT(min_y, 3.0);  // went down the known corridor, not straight through unknown cells
}

TEST_F(PathPlannerTest, KeepsThePreviousPathUntilItCrossesAnObstacle) {
  Add(ColumnsDelta(0, 0, 20, 20, 0));
  const PathResult first = Plan({2, 10}, {18, 10, 18, 10});
  ASSERT_TRUE(first.found);
  std::vector<Vec2> previous;
  for (const Vec3& w : first.waypoints) previous.push_back({w.x, w.y});

  const PathResult again = Plan({3, 10.2}, {18, 10, 18, 10}, previous);  // walked a bit
  EXPECT_TRUE(again.reused_previous);
  EXPECT_EQ(again.expanded, 0u);
  EXPECT_NEAR(again.waypoints.back().x, first.waypoints.back().x, 1e-9);

  Add(ColumnsDelta(9, 5, 9.5, 15, 3));  // a wall appears across the old path
  const PathResult replanned = Plan({3, 10.2}, {18, 10, 18, 10}, previous);
  ASSERT_TRUE(replanned.found);
  EXPECT_FALSE(replanned.reused_previous);
  EXPECT_NE(WorstStateAlong(replanned), CellState::kObstacle);
}

TEST_F(PathPlannerTest, GoalIsARegionAndUnreachableGoalsAreReported) {
  Add(ColumnsDelta(0, 0, 20, 20, 0));
  Add(ColumnsDelta(14, 8, 18, 12, 4));  // a building: its footprint is all obstacle
  const PathResult p = Plan({2, 10}, {14, 8, 18, 12});
  ASSERT_TRUE(p.found);
  const Vec3 end = p.waypoints.back();
  EXPECT_LE(end.x, 14.0);
  EXPECT_GE(end.x, 14.0 - 1.0 - 0.2);  // within the goal tolerance of the footprint

  // Walled in completely: no way out through known or unknown cells within the window.
  Add(ColumnsDelta(0, 0, 1, 20, 3));
  Add(ColumnsDelta(0, 0, 20, 1, 3));
  Add(ColumnsDelta(0, 19, 20, 20, 3));
  Add(ColumnsDelta(4, 0, 5, 20, 3));
  const PathResult blocked = Plan({2, 10}, {18, 10, 18, 10});
  EXPECT_FALSE(blocked.found);
  EXPECT_GT(blocked.expanded, 0u);
}

TEST_F(PathPlannerTest, PathEndsWithinTheToleranceOfTheGoalMeasuredAsADistance) {
  Add(ColumnsDelta(0, 0, 20, 20, 0));
  // Approached diagonally, a goal widened by 1 m per axis would let the path stop at the
  // widened square's corner, about 1.41 m from the goal point.
  for (const Vec2 start : {Vec2{2, 2}, Vec2{18, 3}, Vec2{3, 17}}) {
    const PathResult p = Plan(start, {10, 10, 10, 10});
    ASSERT_TRUE(p.found);
    const Vec3 end = p.waypoints.back();
    EXPECT_LE(std::hypot(end.x - 10, end.y - 10), 1.0) << end.x << ", " << end.y;
    // A previous path ending outside the tolerance is not reused either.
    const PathResult again = Plan(start, {10, 10, 10, 10}, {start, {10.9, 10.9}});
    ASSERT_TRUE(again.found);
    EXPECT_FALSE(again.reused_previous);
  }
}

TEST_F(PathPlannerTest, BadQueriesAreRejected) {
  Add(ColumnsDelta(0, 0, 2, 2, 0));
  PathQuery q;
  q.start = {std::nan(""), 0};
  EXPECT_EQ(engine_->spatial().PlanPath("ann", q).status().code(),
            absl::StatusCode::kInvalidArgument);
  q.start = {0, 0};
  q.goal = {5, 5, 4, 4};
  EXPECT_EQ(engine_->spatial().PlanPath("ann", q).status().code(),
            absl::StatusCode::kInvalidArgument);
  q.goal = {1, 1, 1, 1};
  q.place = "kitchen";
  EXPECT_EQ(engine_->spatial().PlanPath("ann", q).status().code(), absl::StatusCode::kNotFound);
  q.place = "";
  q.goal = {9e5, 0, 9e5, 0};  // 900 km away: beyond the search window limit
  EXPECT_EQ(engine_->spatial().PlanPath("ann", q).status().code(),
            absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(engine_->spatial().PlanPath("bob", q).status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace ella::engine
