// SpatialStore: persistence, validation and agent deletion.
#include "ella/engine/spatial/spatial_store.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine_fixture.h"
#include "spatial_helpers.h"

namespace ella::engine {
namespace {

using testing::ColumnsDelta;
using testing::kDay1;

class SpatialStoreTest : public testing::EngineTest {
 protected:
  void SetUp() override {
    EngineTest::SetUp();
    CreateAgent("ann");
  }
  static ObjectObservation Bench(double x) {
    ObjectObservation o;
    o.tag = "bench";
    o.points = {{x, 0, 0.4}, {x + 0.5, 0, 0.4}};
    o.feature = {1, 0, 0};
    return o;
  }
};

TEST_F(SpatialStoreTest, EverythingSurvivesARestart) {
  testing::SyntheticWorld world;
  world.boxes.push_back({{6, -3, 0}, {9, 3, 3}, {200, 40, 40}, 1});
  testing::ObserveWorld(*engine_, "ann", world, {{{0, 0, 1.5}, {8, 0, 0.5}}});
  // A room indoors at finer voxels.
  perception::VolumeIntegrator::Config fine;
  fine.voxel_size_m = 0.025;
  perception::VolumeIntegrator integrator(fine);
  const perception::RgbdFrame frame =
      testing::RenderFrame(world, 64, 64, 90, testing::LookAt({0, 0, 1.5}, {8, 0, 0.5}));
  ASSERT_TRUE(engine_->spatial().IntegrateVoxels("ann", "cafe", *integrator.Integrate(frame)).ok());
  const auto ids = *engine_->spatial().ObserveObjects("ann", "", kDay1, {Bench(1), Bench(10)});

  const std::vector<PlaceInfo> before = *engine_->spatial().Places("ann");
  const OccupancyWindow map_before = *engine_->spatial().Occupancy("ann", "", std::nullopt, 4096);
  Reopen();
  const std::vector<PlaceInfo> after = *engine_->spatial().Places("ann");
  ASSERT_EQ(after.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(after[i].place, before[i].place);
    EXPECT_EQ(after[i].voxel_size_m, before[i].voxel_size_m);
    EXPECT_EQ(after[i].voxels, before[i].voxels);
    EXPECT_EQ(after[i].occupancy.free_cells, before[i].occupancy.free_cells);
    EXPECT_EQ(after[i].occupancy.obstacle_cells, before[i].occupancy.obstacle_cells);
  }
  EXPECT_EQ(after[1].place, "cafe");
  EXPECT_EQ(after[1].voxel_size_m, 0.025);
  const OccupancyWindow map_after = *engine_->spatial().Occupancy("ann", "", std::nullopt, 4096);
  EXPECT_EQ(map_after.cells, map_before.cells);

  const SpatialObject bench = *engine_->spatial().GetObject("ann", ids[1].object_id);
  EXPECT_NEAR(bench.centroid.x, 10.25, 1e-5);
  EXPECT_EQ(bench.first_seen, kDay1);
  // Ids continue after the restart; the next observation of a bench merges.
  const auto more = *engine_->spatial().ObserveObjects("ann", "", kDay1 + 1, {Bench(1), Bench(30)});
  EXPECT_TRUE(more[0].merged);
  EXPECT_EQ(more[0].object_id, ids[0].object_id);
  EXPECT_GT(more[1].object_id, ids[1].object_id);
}

TEST_F(SpatialStoreTest, RepeatedVoxelsAccumulateHitsNotVoxels) {
  const perception::VoxelDelta ground = ColumnsDelta(0, 0, 2, 2, 0);
  const IntegrateStats first = *engine_->spatial().IntegrateVoxels("ann", "", ground);
  EXPECT_EQ(first.voxels_added, 400u);
  EXPECT_EQ(first.cells_changed, 400u);
  const IntegrateStats second = *engine_->spatial().IntegrateVoxels("ann", "", ground);
  EXPECT_EQ(second.voxels_added, 0u);
  EXPECT_EQ(second.cells_changed, 0u);
  EXPECT_EQ(second.blocks_written, first.blocks_written);
  EXPECT_EQ((*engine_->spatial().Places("ann"))[0].voxels, 400u);
}

TEST_F(SpatialStoreTest, BadDeltasAreRejectedNamingTheField) {
  SpatialStore& s = engine_->spatial();
  const auto code_and_message = [&](const perception::VoxelDelta& d,
                                    const std::string& place = "") {
    absl::Status status = s.IntegrateVoxels("ann", place, d).status();
    return std::make_pair(status.code(), std::string(status.message()));
  };
  perception::VoxelDelta d = ColumnsDelta(0, 0, 1, 1, 0);
  d.voxel_size_m = std::nan("");
  EXPECT_EQ(code_and_message(d).first, absl::StatusCode::kInvalidArgument);
  d.voxel_size_m = 0.5;  // coarser than an occupancy cell
  EXPECT_NE(code_and_message(d).second.find("voxel_size_m"), std::string::npos);
  d = ColumnsDelta(0, 0, 1, 1, 0);
  d.blocks[0].voxels[0].hits = 0;
  EXPECT_NE(code_and_message(d).second.find("blocks[0].voxels"), std::string::npos);
  d = ColumnsDelta(0, 0, 1, 1, 0);
  d.blocks[0].voxels.push_back(d.blocks[0].voxels[0]);  // repeated index
  EXPECT_EQ(code_and_message(d).first, absl::StatusCode::kInvalidArgument);
  d = ColumnsDelta(0, 0, 1, 1, 0);
  d.blocks.push_back(d.blocks[0]);
  EXPECT_NE(code_and_message(d).second.find("appears twice"), std::string::npos);
  d = ColumnsDelta(0, 0, 1, 1, 0);
  d.blocks[0].voxels[0].index = 512;
  EXPECT_EQ(code_and_message(d).first, absl::StatusCode::kInvalidArgument);
  d = ColumnsDelta(0, 0, 1, 1, 0);
  d.blocks[0].block.x = 1 << 30;
  EXPECT_NE(code_and_message(d).second.find("blocks[0].index"), std::string::npos);
  // A place keeps the voxel size it started with.
  ASSERT_TRUE(s.IntegrateVoxels("ann", "", ColumnsDelta(0, 0, 1, 1, 0)).ok());
  d = ColumnsDelta(0, 0, 1, 1, 0);
  d.voxel_size_m = 0.05;
  EXPECT_NE(code_and_message(d).second.find("holds 0.1 m voxels"), std::string::npos);
  EXPECT_EQ(s.IntegrateVoxels("nobody", "", ColumnsDelta(0, 0, 1, 1, 0)).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ((*s.Places("ann"))[0].voxels, 100u);  // only the good delta landed
  EXPECT_EQ(s.Occupancy("ann", "attic", std::nullopt, 100).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(s.Occupancy("ann", "", std::nullopt, 0).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(SpatialStoreTest, DeletingTheAgentDropsItsSpatialMemory) {
  ASSERT_TRUE(engine_->spatial().IntegrateVoxels("ann", "", ColumnsDelta(0, 0, 1, 1, 0)).ok());
  ASSERT_TRUE(engine_->spatial().ObserveObjects("ann", "", kDay1, {Bench(0)}).ok());
  ASSERT_TRUE(engine_->agents().Delete("ann").ok());
  EXPECT_EQ(engine_->spatial().Places("ann").status().code(), absl::StatusCode::kNotFound);
  CreateAgent("ann");  // a new agent of the same name starts empty, also after a restart
  Reopen();
  EXPECT_TRUE(engine_->spatial().Places("ann")->empty());
  EXPECT_TRUE(engine_->spatial().ListObjects("ann", {})->empty());
}

class SpatialQuotaTest : public SpatialStoreTest {
 protected:
  void SetUp() override {
    limits_.max_bytes_per_agent = 4000;
    SpatialStoreTest::SetUp();
  }
};

TEST_F(SpatialQuotaTest, VoxelsCountTowardsTheByteQuota) {
  ASSERT_TRUE(engine_->spatial().IntegrateVoxels("ann", "", ColumnsDelta(0, 0, 1, 1, 0)).ok());
  const absl::Status s =
      engine_->spatial().IntegrateVoxels("ann", "", ColumnsDelta(0, 0, 10, 10, 0)).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(s.message().find("quota"), std::string::npos);
  EXPECT_EQ((*engine_->spatial().Places("ann"))[0].voxels, 100u);
}

}  // namespace
}  // namespace ella::engine
