#include "perception_step.h"

#include <gtest/gtest.h>

#include <cstring>

namespace ella::agent {
namespace {

constexpr uint32_t kSide = 16;

template <typename T>
std::string Pack(const std::vector<T>& values) {
  std::string bytes(values.size() * sizeof(T), '\0');
  std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

/// A wall 4 m ahead: the left half of the frame is Bob (an agent), the right half an apple.
sim::v1::Observation WallWithBobAndAnApple() {
  sim::v1::Observation o;
  o.set_width(kSide);
  o.set_height(kSide);
  o.set_fov_deg(90);
  o.set_rgb(std::string(kSide * kSide * 3, '\x80'));
  o.set_depth(Pack(std::vector<float>(kSide * kSide, 4.0f)));
  std::vector<int32_t> ids(kSide * kSide);
  for (uint32_t y = 0; y < kSide; ++y) {
    for (uint32_t x = 0; x < kSide; ++x) ids[y * kSide + x] = x < kSide / 2 ? 7 : 9;
  }
  o.set_segmentation(Pack(ids));
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) o.add_extrinsics(r == c ? 1.0 : 0.0);
  }
  sim::v1::SegmentLabel* bob = o.add_labels();
  bob->set_id(7);
  bob->set_type("agent");
  bob->set_name("Bob");
  sim::v1::SegmentLabel* apple = o.add_labels();
  apple->set_id(9);
  apple->set_type("item");
  apple->set_name("apple");
  o.set_current_place("Sunrise Bakery");
  return o;
}

uint64_t Hits(const perception::VoxelDelta& delta) {
  uint64_t hits = 0;
  for (const perception::BlockDelta& b : delta.blocks) {
    for (const perception::VoxelSample& v : b.voxels) hits += v.hits;
  }
  return hits;
}

TEST(PerceptionStepTest, AgentsAreSeenButLeftOutOfTheVolume) {
  PerceptionStep step({});
  absl::StatusOr<FramePerception> seen = step.Perceive(WallWithBobAndAnApple());
  ASSERT_TRUE(seen.ok()) << seen.status();
  EXPECT_EQ(seen->place, "Sunrise Bakery");
  EXPECT_EQ(seen->agents_in_view, std::vector<std::string>{"Bob"});
  EXPECT_EQ(seen->objects_in_view, std::vector<std::string>{"apple"});
  // Only the apple's half of the pixels reaches the volume, at the indoor voxel size.
  EXPECT_EQ(Hits(seen->delta), kSide * kSide / 2);
  EXPECT_DOUBLE_EQ(seen->delta.voxel_size_m, 0.05);
  ASSERT_EQ(seen->objects.size(), 2u);
  EXPECT_EQ(seen->objects[0].tag, "Bob");
  EXPECT_EQ(seen->objects[1].tag, "apple");
  EXPECT_NEAR(seen->objects[1].centroid.z(), 4.0, 0.1);

  // Outdoors the open-space voxels are used.
  sim::v1::Observation outdoors = WallWithBobAndAnApple();
  outdoors.set_current_place("");
  seen = step.Perceive(outdoors);
  ASSERT_TRUE(seen.ok()) << seen.status();
  EXPECT_DOUBLE_EQ(seen->delta.voxel_size_m, 0.1);
}

TEST(PerceptionStepTest, AMalformedObservationNamesTheField) {
  PerceptionStep step({});
  sim::v1::Observation o = WallWithBobAndAnApple();
  o.set_depth(o.depth().substr(4));
  absl::Status s = step.Perceive(o).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("observation.depth"), std::string::npos) << s;
  o = WallWithBobAndAnApple();
  o.clear_extrinsics();
  EXPECT_NE(step.Perceive(o).status().message().find("observation.extrinsics"), std::string::npos);
  o = WallWithBobAndAnApple();
  o.set_segmentation("");
  EXPECT_NE(step.Perceive(o).status().message().find("observation.segmentation"),
            std::string::npos);
}

}  // namespace
}  // namespace ella::agent
