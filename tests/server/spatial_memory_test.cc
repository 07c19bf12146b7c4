// SpatialMemory over gRPC on loopback: perception on the client side, voxel deltas and object
// observations to the server, the occupancy map (cells and PNG), paths, objects and regions;
// persistence across a server restart; bad inputs with their status and field.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "ella/client/spatial_requests.h"
#include "ella/perception/object_candidates.h"
#include "ella/perception/volume_integrator.h"
#include "server_fixture.h"
#include "synthetic_world.h"

namespace ella::server {
namespace {

namespace v1 = ::ella::memory::v1;
using ::ella::testing::ServerTest;

using ::ella::testing::kDay1Seconds;

class SpatialMemoryTest : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    v1::CreateAgentRequest request;
    request.set_agent_id("alice");
    ASSERT_TRUE(client_->CreateAgent(request).ok());
    world_.boxes.push_back({{6, -3, 0}, {9, 3, 3}, {200, 40, 40}, 1});       // a shop
    world_.boxes.push_back({{3, 4, 0}, {3.5, 4.5, 1.8}, {40, 40, 220}, 2});  // a person in blue
  }

  /// Walks along the street looking at the shop: one frame per metre.
  void Walk() {
    perception::VolumeIntegrator integrator({});
    for (double y = -4; y <= 4; y += 1) {
      perception::LabelledMasks masks;
      const perception::RgbdFrame frame = testing::RenderFrame(
          world_, 256, 256, 90, testing::LookAt({2, y, 1.5}, {8, y, 0.5}), &masks.labels);
      // The person is not scenery: left out of the volume grid, sent as an object.
      std::vector<uint8_t> keep(masks.labels.size());
      for (size_t i = 0; i < keep.size(); ++i) keep[i] = masks.labels[i] != 2;
      absl::StatusOr<perception::VoxelDelta> delta = integrator.Integrate(frame, &keep);
      ASSERT_TRUE(delta.ok()) << delta.status();
      auto integrated =
          client_->IntegrateVoxels(client::IntegrateVoxelsRequestOf("alice", "", *delta));
      ASSERT_TRUE(integrated.ok()) << integrated.status();
      masks.tags = {{1, "shop"}, {2, "person"}};
      perception::CandidateConfig candidate_config;
      candidate_config.allow_absent_labels = true;  // the person is out of view at times
      auto candidates = perception::ExtractObjectCandidates(frame, masks, candidate_config);
      ASSERT_TRUE(candidates.ok()) << candidates.status();
      if (candidates->empty()) continue;
      auto observed = client_->ObserveObjects(client::ObserveObjectsRequestOf(
          "alice", "", kDay1Seconds + static_cast<int64_t>(y + 4), *candidates));
      ASSERT_TRUE(observed.ok()) << observed.status();
    }
  }

  testing::SyntheticWorld world_;
};

TEST_F(SpatialMemoryTest, AWalkBuildsAMapToPlanOnThatSurvivesARestart) {
  Walk();
  v1::GetOccupancyMapRequest map;
  map.set_agent_id("alice");
  map.set_include_cells(true);
  map.set_render_png(true);
  absl::StatusOr<v1::GetOccupancyMapResponse> got = client_->GetOccupancyMap(map);
  ASSERT_TRUE(got.ok()) << got.status();
  ASSERT_GT(got->width(), 10u);
  EXPECT_EQ(got->cells().size(), static_cast<size_t>(got->width()) * got->height());
  EXPECT_GT(got->free_cells(), 1000u);
  EXPECT_GT(got->obstacle_cells(), 50u);
  const std::vector<uint8_t> png(got->png().begin(), got->png().end());
  const cv::Mat image = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, static_cast<int>(got->width()));

  v1::PlanPathRequest plan;
  plan.set_agent_id("alice");
  plan.mutable_start()->set_x(3);
  plan.mutable_start()->set_y(-3.5);
  v1::Rect* goal = plan.mutable_goal();
  goal->set_min_x(3), goal->set_max_x(3), goal->set_min_y(3.5), goal->set_max_y(3.5);
  absl::StatusOr<v1::PlanPathResponse> path = client_->PlanPath(plan);
  ASSERT_TRUE(path.ok()) << path.status();
  ASSERT_TRUE(path->found());
  EXPECT_GE(path->length_m(), 5.0);  // 7 m, less the goal tolerance

  v1::ListObjectsRequest objects;
  objects.set_agent_id("alice");
  absl::StatusOr<v1::ListObjectsResponse> listed = client_->ListObjects(objects);
  ASSERT_TRUE(listed.ok()) << listed.status();
  int shops = 0, people = 0;
  for (const v1::SpatialObject& o : listed->objects()) {
    shops += o.tag() == "shop";
    people += o.tag() == "person";
    if (o.tag() == "person") {
      EXPECT_TRUE(o.dynamic());
    }
  }
  EXPECT_EQ(shops, 1);   // nine views of one shop merged
  EXPECT_EQ(people, 1);  // and of one person

  Restart();
  absl::StatusOr<v1::GetOccupancyMapResponse> again = client_->GetOccupancyMap(map);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->cells(), got->cells());
  EXPECT_EQ(again->png(), got->png());
  absl::StatusOr<v1::ListObjectsResponse> relisted = client_->ListObjects(objects);
  ASSERT_TRUE(relisted.ok());
  EXPECT_EQ(relisted->objects_size(), listed->objects_size());
  v1::ListPlacesRequest places;
  places.set_agent_id("alice");
  absl::StatusOr<v1::ListPlacesResponse> listed_places = client_->ListPlaces(places);
  ASSERT_TRUE(listed_places.ok());
  ASSERT_EQ(listed_places->places_size(), 1);
  EXPECT_DOUBLE_EQ(listed_places->places(0).voxel_size_m(), 0.1);
  EXPECT_TRUE(listed_places->places(0).has_bounds());
}

TEST_F(SpatialMemoryTest, RegionsClusterTheBuildingsItIsGiven) {
  v1::GetRegionsRequest r;
  r.set_agent_id("alice");
  for (int i = 0; i < 4; ++i) {
    v1::Building* b = r.add_buildings();
    b->set_name(i < 2 ? "west" + std::to_string(i) : "east" + std::to_string(i));
    const double x = i < 2 ? i * 15.0 : 300 + i * 15.0;
    b->mutable_footprint()->set_min_x(x);
    b->mutable_footprint()->set_max_x(x + 10);
    b->mutable_footprint()->set_max_y(10);
  }
  absl::StatusOr<v1::GetRegionsResponse> regions = client_->GetRegions(r);
  ASSERT_TRUE(regions.ok()) << regions.status();
  ASSERT_EQ(regions->regions_size(), 2);
  for (const v1::Region& region : regions->regions()) {
    ASSERT_EQ(region.buildings_size(), 2);
    EXPECT_EQ(region.buildings(0).substr(0, 4), region.buildings(1).substr(0, 4));
  }
}

TEST_F(SpatialMemoryTest, EveryBadInputGetsItsStatusAndWritesNothing) {
  const auto integrate = [&](const v1::IntegrateVoxelsRequest& r) {
    return client_->IntegrateVoxels(r).status();
  };
  v1::IntegrateVoxelsRequest voxels;
  voxels.set_agent_id("alice");
  voxels.set_voxel_size_m(0.1);
  v1::VoxelBlock* block = voxels.add_blocks();
  block->add_indices(3);
  absl::Status s = integrate(voxels);  // hits missing
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("blocks[0].hits"), std::string::npos) << s;
  block->add_hits(2);
  block->set_colors("xy");
  EXPECT_NE(integrate(voxels).message().find("blocks[0].colors"), std::string::npos);
  block->clear_colors();
  block->set_indices(0, 100000);
  EXPECT_NE(integrate(voxels).message().find("blocks[0].indices[0]"), std::string::npos);
  block->set_indices(0, 3);
  voxels.set_voxel_size_m(std::numeric_limits<double>::infinity());
  EXPECT_NE(integrate(voxels).message().find("voxel_size_m"), std::string::npos);
  voxels.set_voxel_size_m(0.1);
  voxels.set_agent_id("nobody");
  EXPECT_EQ(integrate(voxels).code(), absl::StatusCode::kNotFound);

  v1::ObserveObjectsRequest objects;
  objects.set_agent_id("alice");
  objects.mutable_time()->set_seconds(kDay1Seconds);
  v1::ObjectObservation* o = objects.add_observations();
  o->set_tag("bench");
  o->add_points(1.0f);
  o->add_points(2.0f);  // not a triple
  o->add_feature(1.0f);
  o->add_feature(0.0f);
  s = client_->ObserveObjects(objects).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("observations[0].points"), std::string::npos) << s;

  v1::GetOccupancyMapRequest map;
  map.set_agent_id("alice");
  EXPECT_EQ(client_->GetOccupancyMap(map).status().code(), absl::StatusCode::kNotFound);
  map.set_max_side(100000);
  EXPECT_EQ(client_->GetOccupancyMap(map).status().code(), absl::StatusCode::kInvalidArgument);

  v1::PlanPathRequest plan;
  plan.set_agent_id("alice");
  plan.mutable_goal()->set_min_x(5);  // min > max
  EXPECT_EQ(client_->PlanPath(plan).status().code(), absl::StatusCode::kInvalidArgument);

  v1::ListObjectsRequest list;
  list.set_agent_id("alice");
  list.set_limit(1000000);
  EXPECT_EQ(client_->ListObjects(list).status().code(), absl::StatusCode::kInvalidArgument);
  list.set_limit(0);
  absl::StatusOr<v1::ListObjectsResponse> none = client_->ListObjects(list);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->objects_size(), 0);  // nothing was written by the rejected calls
  v1::ListPlacesRequest places;
  places.set_agent_id("alice");
  EXPECT_EQ(client_->ListPlaces(places)->places_size(), 0);
}

}  // namespace
}  // namespace ella::server
