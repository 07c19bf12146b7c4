#include "renderer.h"

#include <cmath>

#include "gtest/gtest.h"
#include "sim_test_towns.h"

namespace ella::sim {
namespace {

using testing::kAnn;
using testing::kBob;

CameraConfig Camera(int width, int height) {
  CameraConfig c;
  c.width = width;
  c.height = height;
  return c;
}

size_t Pixel(const Frame& f, int u, int v) { return static_cast<size_t>(v) * f.width + u; }

TEST(RendererTest, AWallAtKnownDistanceHasExactDepthAndItsId) {
  World world(testing::TinyTown(), WorldConfig{});
  ASSERT_TRUE(world.Teleport(kBob, {30, 50}, 180).ok());  // facing -x; the wall's face is x = 22
  Renderer renderer(world);
  const Frame f = renderer.Render(kBob, Camera(65, 65));
  int wall_pixels = 0;
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const size_t i = Pixel(f, u, v);
      if (f.segmentation[i] != SegmentIds::Building(2)) continue;
      ++wall_pixels;
      // z-depth along the view axis: 8 m for every pixel on a wall facing the camera.
      EXPECT_NEAR(f.depth[i], 8.0, 1e-4) << u << "," << v;
    }
  EXPECT_GT(wall_pixels, 65 * 20);
  EXPECT_EQ(f.segmentation[Pixel(f, 32, 32)], SegmentIds::Building(2));
  // Through the extrinsic (camera-to-world, OpenCV axes) the pixel lands on the wall plane.
  const double focal = (65 / 2.0) / std::tan(Radians(90) / 2);
  for (int u : {5, 32, 60}) {
    const size_t i = Pixel(f, u, 32);
    ASSERT_EQ(f.segmentation[i], SegmentIds::Building(2));
    const double z = f.depth[i], x = (u + 0.5 - 32.5) / focal * z, y = 0;
    const auto& e = f.extrinsics;
    const double wx = e[0] * x + e[1] * y + e[2] * z + e[3];
    const double wz = e[8] * x + e[9] * y + e[10] * z + e[11];
    EXPECT_NEAR(wx, 22.0, 1e-4);
    EXPECT_NEAR(wz, 1.6, 1e-4);
  }
  const std::vector<SegmentLabel> labels = renderer.Labels(f);
  bool named = false;
  for (const SegmentLabel& l : labels)
    named |= l.id == SegmentIds::Building(2) && l.type == "building" && l.name == "Wall";
  EXPECT_TRUE(named);
}

TEST(RendererTest, GroundDepthFollowsEyeHeightAndSkyIsEmpty) {
  World world(testing::TinyTown(), WorldConfig{});
  ASSERT_TRUE(world.Teleport(kAnn, {85, 10}, 90).ok());  // looking north over open ground
  ASSERT_TRUE(world.Teleport(kBob, {95, 95}, 0).ok());
  Renderer renderer(world);
  const Frame f = renderer.Render(kAnn, Camera(64, 64));
  const double focal = 32 / std::tan(Radians(45));
  for (int v : {40, 50, 63}) {
    const double b = (v + 0.5 - 32) / focal;
    const size_t i = Pixel(f, 20, v);
    EXPECT_EQ(f.segmentation[i], SegmentIds::kGround);
    EXPECT_NEAR(f.depth[i], 1.6 / b, 1e-3 * (1.6 / b));
  }
  EXPECT_EQ(f.depth[Pixel(f, 20, 0)], 0.0f);
  EXPECT_EQ(f.segmentation[Pixel(f, 20, 0)], 0);
  EXPECT_GT(f.rgb[Pixel(f, 20, 0) * 3 + 2], f.rgb[Pixel(f, 20, 0) * 3]);  // sky is blue
}

TEST(RendererTest, OtherAgentsAppearWithTheirIdAndColours) {
  World world(testing::TinyTown(), WorldConfig{});
  ASSERT_TRUE(world.Teleport(kAnn, {85, 10}, 90).ok());
  ASSERT_TRUE(world.Teleport(kBob, {85, 15}, 0).ok());
  Renderer renderer(world);
  const Frame f = renderer.Render(kAnn, Camera(65, 65));
  const size_t centre = Pixel(f, 32, 32);
  EXPECT_EQ(f.segmentation[centre], SegmentIds::Agent(kBob));
  EXPECT_NEAR(f.depth[centre], 5 - 0.3, 1e-4);  // the body's front at the camera's height
  // Lower, the shirt: Bob's colour.
  const double focal = 32.5;
  const int shirt_row = static_cast<int>(std::lround(32.5 + focal * (1.6 - 1.1) / 4.7 - 0.5));
  const size_t shirt = Pixel(f, 32, shirt_row);
  ASSERT_EQ(f.segmentation[shirt], SegmentIds::Agent(kBob));
  EXPECT_EQ(f.rgb[shirt * 3], world.town().characters[kBob].shirt[0]);
  bool named = false;
  for (const SegmentLabel& l : renderer.Labels(f)) named |= l.type == "agent" && l.name == "Bob";
  EXPECT_TRUE(named);
  // Seen from behind a building, nobody: move Bob behind the store.
  ASSERT_TRUE(world.Teleport(kAnn, {45, 50}, 90).ok());
  ASSERT_TRUE(world.Teleport(kBob, {45, 75}, 0).ok());
  const Frame hidden = renderer.Render(kAnn, Camera(65, 65));
  for (int32_t id : hidden.segmentation) EXPECT_NE(id, SegmentIds::Agent(kBob));
}

TEST(RendererTest, InsideAPlaceTheCameraSeesItsInterior) {
  World world(testing::TinyTown(), WorldConfig{});
  ASSERT_TRUE(world.Teleport(kBob, {45, 55}, 90).ok());
  Action enter = MakeAction(ActionKind::kEnter);
  enter.text = "Corner Market";
  world.Step({Action{}, enter});
  ASSERT_EQ(world.agents()[kBob].place, 0);
  Renderer renderer(world);
  const Frame f = renderer.Render(kBob, Camera(32, 32));
  for (size_t i = 0; i < f.segmentation.size(); ++i) {
    EXPECT_EQ(f.segmentation[i], SegmentIds::Building(0));
    EXPECT_GT(f.depth[i], 0);
    EXPECT_LT(f.depth[i], 15);
  }
}

TEST(RendererTest, FramesAreDeterministicAndLargeFramesWork) {
  World world(testing::TinyTown(), WorldConfig{});
  Renderer renderer(world);
  const Frame a = renderer.Render(kAnn, Camera(512, 512)),
              b = renderer.Render(kAnn, Camera(512, 512));
  EXPECT_EQ(a.rgb.size(), 512u * 512 * 3);
  EXPECT_EQ(a.depth.size(), 512u * 512);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_EQ(a.segmentation, b.segmentation);
  CameraConfig only_depth = Camera(16, 8);
  only_depth.rgb = only_depth.segmentation = false;
  const Frame d = renderer.Render(kAnn, only_depth);
  EXPECT_TRUE(d.rgb.empty());
  EXPECT_TRUE(d.segmentation.empty());
  EXPECT_EQ(d.depth.size(), 128u);
  EXPECT_FALSE(ValidateCamera(Camera(0, 8)).ok());
  EXPECT_FALSE(ValidateCamera(Camera(2000, 8)).ok());
}

}  // namespace
}  // namespace ella::sim
