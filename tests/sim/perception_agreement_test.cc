// ella-sim's frames read back through the perception library give the scene's geometry: the
// camera conventions (OpenCV axes, camera-to-world, vertical fov, z-depth) agree.
#include "ella/perception/camera.h"
#include "gtest/gtest.h"
#include "renderer.h"
#include "sim_test_towns.h"

namespace ella::sim {
namespace {

TEST(PerceptionAgreementTest, BackProjectedPixelsLieOnTheWallAndTheGround) {
  World world(testing::TinyTown(), WorldConfig{});
  ASSERT_TRUE(world.Teleport(1, {30, 50}, 180).ok());  // the wall's face is x = 22
  Renderer renderer(world);
  CameraConfig camera;
  camera.width = 96;
  camera.height = 72;
  camera.fov_deg = 70;
  camera.pitch_deg = -10;
  const Frame frame = renderer.Render(1, camera);
  perception::RgbdFrame rgbd;
  rgbd.width = frame.width;
  rgbd.height = frame.height;
  rgbd.rgb = frame.rgb;
  rgbd.depth = frame.depth;
  rgbd.fov_deg = frame.fov_deg;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) rgbd.extrinsic(r, c) = frame.extrinsics[r * 4 + c];
  absl::StatusOr<perception::PinholeCamera> pinhole = perception::PinholeCamera::FromFrame(rgbd);
  ASSERT_TRUE(pinhole.ok()) << pinhole.status();
  int wall = 0, ground = 0;
  for (int v = 0; v < frame.height; ++v)
    for (int u = 0; u < frame.width; ++u) {
      const size_t i = static_cast<size_t>(v) * frame.width + u;
      const Eigen::Vector3d p = pinhole->PixelToWorld(u, v, frame.depth[i]);
      if (frame.segmentation[i] == SegmentIds::Building(2)) {
        ++wall;
        EXPECT_NEAR(p.x(), 22.0, 1e-3);
        EXPECT_GE(p.z(), -1e-3);
        EXPECT_LE(p.z(), 6.0 + 1e-3);
      } else if (frame.segmentation[i] == SegmentIds::kGround ||
                 frame.segmentation[i] == SegmentIds::kStreet) {
        ++ground;
        EXPECT_NEAR(p.z(), 0.0, 1e-3);
      }
    }
  EXPECT_GT(wall, 500);
  EXPECT_GT(ground, 500);
}

}  // namespace
}  // namespace ella::sim
