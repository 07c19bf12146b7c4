// The occupancy map derived from voxel deltas (paper section 4.1.1), through the engine.
#include <gtest/gtest.h>

#include <cmath>

#include "engine_fixture.h"
#include "spatial_helpers.h"

namespace ella::engine {
namespace {

using testing::ColumnsDelta;

class OccupancyGridTest : public testing::EngineTest {
 protected:
  void SetUp() override {
    EngineTest::SetUp();
    CreateAgent("ann");
  }
  OccupancyWindow Window(const Rect2& bounds) {
    absl::StatusOr<OccupancyWindow> w = engine_->spatial().Occupancy("ann", "", bounds, 4096);
    EXPECT_TRUE(w.ok()) << w.status();
    return *w;
  }
  CellState StateAt(double x, double y) {
    const OccupancyWindow w = Window({x, y, x, y});
    return w.cells.at(0);
  }
};

TEST_F(OccupancyGridTest, BoxWallsAreObstaclesAndTheStreetIsFree) {
  testing::SyntheticWorld world;
  world.boxes.push_back({{6, -3, 0}, {9, 3, 3}, {200, 40, 40}, 1});
  // Looking at the box from the street, from three points along it; full-resolution frames
  // sample the street densely enough that every cell up to the wall is seen.
  testing::ObserveWorld(
      *engine_, "ann", world,
      {{{2, -2, 1.5}, {8, -2, 0.5}}, {{2, 0, 1.5}, {8, 0, 0.5}}, {{2, 2, 1.5}, {8, 2, 0.5}}}, 512);
  EXPECT_EQ(StateAt(3.05, 0.05), CellState::kFree);  // street in front of the box
  EXPECT_EQ(StateAt(4.55, -1.05), CellState::kFree);
  EXPECT_EQ(StateAt(5.95, 0.05), CellState::kObstacle);   // the front wall, within a voxel
  EXPECT_EQ(StateAt(7.55, 0.05), CellState::kUnknown);    // inside, never seen
  EXPECT_EQ(StateAt(-20.05, 0.05), CellState::kUnknown);  // behind the cameras

  // The whole wall is an obstacle line: every cell of x in [5.9, 6.1) for |y| < 2.5.
  const OccupancyWindow wall = Window({5.85, -2.45, 6.05, 2.45});
  for (uint32_t row = 0; row < wall.height; ++row) {
    bool obstacle = false;
    for (uint32_t col = 0; col < wall.width; ++col) {
      obstacle |= wall.cells[row * wall.width + col] == CellState::kObstacle;
    }
    EXPECT_TRUE(obstacle) << "row " << row;
  }
}

TEST_F(OccupancyGridTest, StandingHeightIsTheLowestSurfaceWithRoomForAPerson) {
  SpatialStore& spatial = engine_->spatial();
  ASSERT_TRUE(spatial.IntegrateVoxels("ann", "", ColumnsDelta(0, 0, 3, 3, 0)).ok());  // ground
  // A canopy 2.5 m up over part of the ground leaves room to stand under it.
  perception::VoxelDelta canopy;
  canopy.voxel_size_m = 0.1;
  for (int32_t x = 10; x < 20; ++x) {
    const perception::VoxelCoord v{x, 10, 25};
    canopy.blocks.push_back({perception::BlockOf(v), {{perception::LocalIndex(v), 1, 0, 200, 0}}});
  }
  std::sort(canopy.blocks.begin(), canopy.blocks.end(),
            [](const auto& a, const auto& b) { return a.block < b.block; });
  // Merge voxels of the same block.
  perception::VoxelDelta merged;
  merged.voxel_size_m = 0.1;
  for (auto& b : canopy.blocks) {
    if (!merged.blocks.empty() && merged.blocks.back().block == b.block) {
      merged.blocks.back().voxels.push_back(b.voxels[0]);
    } else {
      merged.blocks.push_back(b);
    }
  }
  ASSERT_TRUE(spatial.IntegrateVoxels("ann", "", merged).ok());
  // A 0.3 m step (a kerb) is walkable; a 0.7 m crate is an obstacle.
  ASSERT_TRUE(spatial.IntegrateVoxels("ann", "", ColumnsDelta(0, 2, 1, 3, 0.3)).ok());
  ASSERT_TRUE(spatial.IntegrateVoxels("ann", "", ColumnsDelta(2, 2, 3, 3, 0.7)).ok());

  const OccupancyWindow w = Window({0.05, 0.05, 2.95, 2.95});
  ASSERT_EQ(w.width, 30u);
  const auto at = [&](int x, int y) { return w.cells[static_cast<size_t>(y) * w.width + x]; };
  const auto height = [&](int x, int y) { return w.heights[static_cast<size_t>(y) * w.width + x]; };
  EXPECT_FLOAT_EQ(height(15, 10), 0.0f);  // under the canopy
  EXPECT_EQ(at(15, 10), CellState::kFree);
  EXPECT_NEAR(height(5, 25), 0.3, 1e-5);
  EXPECT_EQ(at(5, 20), CellState::kFree);       // the kerb's edge: 0.3 m step
  EXPECT_EQ(at(20, 25), CellState::kObstacle);  // crate edge cell
  EXPECT_EQ(at(19, 25), CellState::kObstacle);  // ground next to it, 0.7 m lower
  EXPECT_EQ(at(25, 25), CellState::kFree);      // the crate's top is flat
  EXPECT_EQ(at(15, 5), CellState::kFree);
}

TEST_F(OccupancyGridTest, StrideThinsLargeWindowsKeepingObstacles) {
  SpatialStore& spatial = engine_->spatial();
  ASSERT_TRUE(spatial.IntegrateVoxels("ann", "", ColumnsDelta(0, 0, 10, 10, 0)).ok());
  ASSERT_TRUE(spatial.IntegrateVoxels("ann", "", ColumnsDelta(5, 0, 5.1, 10, 2)).ok());
  absl::StatusOr<OccupancyWindow> w = spatial.Occupancy("ann", "", std::nullopt, 10);
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_EQ(w->width, 10u);
  EXPECT_NEAR(w->cell_size_m, 1.0, 1e-9);
  EXPECT_EQ(w->cells[5], CellState::kObstacle);  // the thin wall survives thinning
  EXPECT_EQ(w->cells[1], CellState::kFree);
  // A window far larger than the map is thinned just the same (and only known cells are read).
  absl::StatusOr<OccupancyWindow> huge =
      spatial.Occupancy("ann", "", Rect2{-1e5, -1e5, 1e5, 1e5}, 100);
  ASSERT_TRUE(huge.ok()) << huge.status();
  EXPECT_EQ(huge->width, 100u);
  EXPECT_EQ(huge->cells[50 * 100 + 50], CellState::kObstacle);  // the map's 10 m in one cell
  EXPECT_EQ(huge->cells[0], CellState::kUnknown);
  absl::StatusOr<std::vector<PlaceInfo>> places = spatial.Places("ann");
  ASSERT_TRUE(places.ok());
  ASSERT_EQ(places->size(), 1u);
  EXPECT_EQ((*places)[0].occupancy.known_cells, 10000u);
  EXPECT_GT((*places)[0].occupancy.obstacle_cells, 100u);
}

}  // namespace
}  // namespace ella::engine
