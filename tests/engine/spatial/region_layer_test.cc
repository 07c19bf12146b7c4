// The region layer: GVD by BFS and spectral clustering of buildings (paper section 4.1.1).
#include <gtest/gtest.h>

#include <set>

#include "engine_fixture.h"
#include "spatial_helpers.h"

namespace ella::engine {
namespace {

class RegionLayerTest : public testing::EngineTest {
 protected:
  void SetUp() override {
    EngineTest::SetUp();
    CreateAgent("ann");
  }
  static std::vector<Building> TwoClusters() {
    std::vector<Building> b;
    // Four buildings around (0, 0) and four around (150, 0), 12 m apart within a cluster.
    for (int cluster = 0; cluster < 2; ++cluster) {
      for (int i = 0; i < 4; ++i) {
        const double x = cluster * 150.0 + (i % 2) * 12.0, y = (i / 2) * 12.0;
        b.push_back({absl::StrCat(cluster == 0 ? "west" : "east", i), {x, y, x + 8, y + 8}});
      }
    }
    return b;
  }
};

TEST_F(RegionLayerTest, WellSeparatedClustersEndInDifferentRegions) {
  absl::StatusOr<RegionsResult> r = engine_->spatial().Regions("ann", "", TwoClusters());
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->regions.size(), 3u);  // round(sqrt(8))
  EXPECT_GT(r->gvd_points, 0u);
  size_t assigned = 0;
  for (const Region& region : r->regions) {
    std::set<char> sides;
    for (const std::string& name : region.buildings) sides.insert(name[0]);
    EXPECT_EQ(sides.size(), 1u) << "a region mixes both clusters";
    assigned += region.buildings.size();
  }
  EXPECT_EQ(assigned, 8u);
}

TEST_F(RegionLayerTest, AWallBetweenBuildingsSeparatesThem) {
  // Two pairs of buildings close together, but a long wall splits the left from the right
  // pair: BFS cannot cross it, so the GVD never links them.
  ASSERT_TRUE(engine_->spatial()
                  .IntegrateVoxels("ann", "", testing::ColumnsDelta(-20, -20, 60, 40, 0))
                  .ok());
  ASSERT_TRUE(engine_->spatial()
                  .IntegrateVoxels("ann", "", testing::ColumnsDelta(19, -20, 21, 40, 5))
                  .ok());
  const std::vector<Building> b = {{"l1", {0, 0, 8, 8}},
                                   {"l2", {0, 12, 8, 20}},
                                   {"r1", {30, 0, 38, 8}},
                                   {"r2", {30, 12, 38, 20}}};
  absl::StatusOr<RegionsResult> r = engine_->spatial().Regions("ann", "", b);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->regions.size(), 2u);
  for (const Region& region : r->regions) {
    ASSERT_EQ(region.buildings.size(), 2u);
    EXPECT_EQ(region.buildings[0][0], region.buildings[1][0]);
  }
}

TEST_F(RegionLayerTest, BuildingsComeFromSemanticMemoryWhenNoneAreGiven) {
  std::vector<SemanticNode> nodes;
  for (const Building& b : TwoClusters()) {
    SemanticNode n;
    n.name = b.name;
    n.type = "building";
    n.location = Vec3{b.footprint.min_x + 4, b.footprint.min_y + 4, 0};
    nodes.push_back(n);
  }
  nodes[0].attributes["footprint"] = "0,0,8,8";
  SemanticNode person;
  person.name = "Bob";
  person.type = "agent";
  person.location = Vec3{70, 0, 0};
  nodes.push_back(person);  // not a building: ignored
  ASSERT_TRUE(engine_->semantic().UpsertNodes("ann", nodes).ok());
  absl::StatusOr<RegionsResult> r = engine_->spatial().Regions("ann", "", {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->buildings.size(), 8u);
  EXPECT_EQ(r->regions.size(), 3u);
  // A building seen but never named joins them, named by its object id.
  ObjectObservation seen;
  seen.tag = "building";
  seen.points = {{300, 0, 0}, {310, 10, 8}};
  seen.feature = {1, 0};
  const auto update = engine_->spatial().ObserveObjects("ann", "", 0, {seen});
  ASSERT_TRUE(update.ok()) << update.status();
  r = engine_->spatial().Regions("ann", "", {});
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->buildings.size(), 9u);
  EXPECT_EQ(r->buildings.back().name, absl::StrCat("building#", (*update)[0].object_id));
  EXPECT_EQ(r->buildings.back().footprint.max_x, 310);
}

TEST_F(RegionLayerTest, BadBuildingsAreRejected) {
  EXPECT_EQ(engine_->spatial().Regions("ann", "", {{"", {0, 0, 1, 1}}}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(engine_->spatial().Regions("ann", "", {{"a", {1, 0, 0, 1}}}).status().code(),
            absl::StatusCode::kInvalidArgument);
  absl::StatusOr<RegionsResult> none = engine_->spatial().Regions("ann", "", {});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->regions.empty());
}

}  // namespace
}  // namespace ella::engine
