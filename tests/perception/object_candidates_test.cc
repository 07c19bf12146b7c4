#include "ella/perception/object_candidates.h"

#include <gtest/gtest.h>

#include "ella/perception/point_cloud.h"
#include "synthetic_world.h"

namespace ella::perception {
namespace {

double Cosine(const std::vector<float>& a, const std::vector<float>& b) {
  double dot = 0;
  for (size_t i = 0; i < a.size(); ++i) dot += static_cast<double>(a[i]) * b[i];
  return dot;  // both unit length
}

struct Scene {
  testing::SyntheticWorld world;
  RgbdFrame frame;
  LabelledMasks masks;
};

Scene TwoObjects() {
  Scene s;
  s.world.boxes.push_back({{5, -2, 0}, {6, -1, 1}, {220, 30, 30}, 7});      // red crate
  s.world.boxes.push_back({{5, 1, 0}, {5.5, 1.5, 1.8}, {30, 30, 220}, 9});  // blue post
  s.frame = testing::RenderFrame(s.world, 160, 120, 80, testing::LookAt({0, 0, 1.5}, {6, 0, 0.5}),
                                 &s.masks.labels);
  s.masks.tags = {{7, "crate"}, {9, "post"}};
  return s;
}

TEST(ObjectCandidatesTest, MasksBecomePointSetsWithBoxesAndFeatures) {
  const Scene s = TwoObjects();
  const std::vector<ObjectCandidate> c = *ExtractObjectCandidates(s.frame, s.masks, {});
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].tag, "crate");
  EXPECT_EQ(c[1].tag, "post");
  for (size_t i = 0; i < 2; ++i) {
    const testing::SyntheticBox& box = s.world.boxes[i];
    const float slack = 0.06f;  // one candidate voxel
    EXPECT_TRUE((c[i].bbox_min.array() >= box.min.cast<float>().array() - slack).all());
    EXPECT_TRUE((c[i].bbox_max.array() <= box.max.cast<float>().array() + slack).all());
    EXPECT_TRUE((c[i].centroid.array() >= c[i].bbox_min.array()).all());
    EXPECT_TRUE((c[i].centroid.array() <= c[i].bbox_max.array()).all());
    EXPECT_GT(c[i].pixel_count, c[i].points.size() / 2);
    EXPECT_EQ(c[i].feature.size(), 384u);
  }
  EXPECT_LT(Cosine(c[0].feature, c[1].feature), 0.9);  // red and blue crops differ
}

// The candidate's points are its mask's back-projected points downsampled to voxels and thinned,
// the same points (to the bit) as going through a cloud would give.
TEST(ObjectCandidatesTest, PointsAreTheMasksDownsampledCloud) {
  const Scene s = TwoObjects();
  CandidateConfig config;
  config.max_points = 50;  // thinning applies too
  const std::vector<ObjectCandidate> c = *ExtractObjectCandidates(s.frame, s.masks, config);
  ASSERT_EQ(c.size(), 2u);
  for (const ObjectCandidate& candidate : c) {
    std::vector<uint8_t> keep(s.masks.labels.size());
    for (size_t i = 0; i < keep.size(); ++i) keep[i] = s.masks.labels[i] == candidate.label;
    const PointCloud cloud = *BackProject(s.frame, config.depth, &keep);
    EXPECT_EQ(candidate.pixel_count, cloud.points.size());
    const PointCloud sparse = DownsampleToVoxels(cloud, config.voxel_size_m);
    ASSERT_GT(sparse.points.size(), config.max_points);
    const size_t stride = (sparse.points.size() + config.max_points - 1) / config.max_points;
    std::vector<Eigen::Vector3f> expected;
    for (size_t i = 0; i < sparse.points.size(); i += stride) expected.push_back(sparse.points[i]);
    EXPECT_EQ(candidate.points, expected) << candidate.tag;
  }
}

TEST(ObjectCandidatesTest, SmallMasksAreSkippedAndPointsCapped) {
  const Scene s = TwoObjects();
  CandidateConfig config;
  config.min_pixels = 1000000;
  EXPECT_TRUE(ExtractObjectCandidates(s.frame, s.masks, config)->empty());
  config = CandidateConfig{};
  config.max_points = 10;
  const auto capped = *ExtractObjectCandidates(s.frame, s.masks, config);
  for (const ObjectCandidate& c : capped) EXPECT_LE(c.points.size(), 10u);
}

TEST(ObjectCandidatesTest, BadMasksAreRejectedNamingTheField) {
  Scene s = TwoObjects();
  s.masks.tags[42] = "ghost";  // a label no pixel has
  absl::Status status = ExtractObjectCandidates(s.frame, s.masks, {}).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("masks.tags[42]"), std::string::npos);
  CandidateConfig lenient;
  lenient.allow_absent_labels = true;
  EXPECT_EQ(ExtractObjectCandidates(s.frame, s.masks, lenient)->size(), 2u);
  s = TwoObjects();
  s.masks.labels.resize(5);
  status = ExtractObjectCandidates(s.frame, s.masks, {}).status();
  EXPECT_NE(status.message().find("masks.labels"), std::string::npos);
  s = TwoObjects();
  s.frame.rgb.clear();
  status = ExtractObjectCandidates(s.frame, s.masks, {}).status();
  EXPECT_NE(status.message().find("frame.rgb"), std::string::npos);
}

}  // namespace
}  // namespace ella::perception
