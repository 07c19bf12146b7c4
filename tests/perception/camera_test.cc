#include "ella/perception/camera.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "synthetic_world.h"

namespace ella::perception {
namespace {

RgbdFrame BlankFrame(uint32_t w, uint32_t h) {
  RgbdFrame f;
  f.width = w;
  f.height = h;
  f.depth.assign(static_cast<size_t>(w) * h, 1.0f);
  f.rgb.assign(static_cast<size_t>(w) * h * 3, 0);
  return f;
}

TEST(CameraTest, CentrePixelLooksAlongTheOpticalAxisAndProjectsBack) {
  RgbdFrame f = BlankFrame(64, 64);
  f.extrinsic = testing::LookAt({1, 2, 1.5}, {11, 2, 1.5});  // looking along +x
  const PinholeCamera camera = *PinholeCamera::FromFrame(f);
  EXPECT_NEAR(camera.focal(), 32.0, 1e-9);  // 90 degrees: focal = half the height
  const Eigen::Vector3d p = camera.PixelToWorld(32, 32, 4.0);
  EXPECT_NEAR(p.x(), 5.0, 1e-9);
  EXPECT_NEAR(p.y(), 2.0 - 0.5 / 32 * 4, 1e-9);  // pixel centre 32.5 is half a pixel right
  const Eigen::Vector2d uv = *camera.WorldToPixel(camera.PixelToWorld(10, 50, 7.0));
  EXPECT_NEAR(uv.x(), 10.5, 1e-9);
  EXPECT_NEAR(uv.y(), 50.5, 1e-9);
  EXPECT_FALSE(camera.WorldToPixel({-5, 2, 1.5}).has_value());  // behind
}

TEST(CameraTest, ImageRightIsWorldRightAndImageTopIsUp) {
  RgbdFrame f = BlankFrame(64, 64);
  f.extrinsic = testing::LookAt({0, 0, 1.5}, {10, 0, 1.5});  // +x forward, so right is -y
  const PinholeCamera camera = *PinholeCamera::FromFrame(f);
  const Eigen::Vector3d right = camera.PixelToWorld(63, 32, 5.0);
  const Eigen::Vector3d top = camera.PixelToWorld(32, 0, 5.0);
  EXPECT_LT(right.y(), -2.0);
  EXPECT_GT(top.z(), 3.0);
}

TEST(CameraTest, ViewMatrixAndOpenGlAxesGiveTheSamePoints) {
  RgbdFrame cv_frame = BlankFrame(32, 24);
  cv_frame.fov_deg = 70;
  cv_frame.extrinsic = testing::LookAt({3, -4, 2}, {0, 5, 0.5});
  const PinholeCamera reference = *PinholeCamera::FromFrame(cv_frame);

  RgbdFrame view = cv_frame;
  view.extrinsic = cv_frame.extrinsic.inverse();
  view.extrinsic_kind = ExtrinsicKind::kWorldToCamera;
  RgbdFrame gl = cv_frame;
  Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
  flip(1, 1) = flip(2, 2) = -1;
  gl.extrinsic = cv_frame.extrinsic * flip;  // the same camera described in OpenGL axes
  gl.axes = CameraAxes::kOpenGl;
  for (const RgbdFrame* f : {&view, &gl}) {
    const PinholeCamera camera = *PinholeCamera::FromFrame(*f);
    EXPECT_TRUE(camera.PixelToWorld(5, 20, 3.0).isApprox(reference.PixelToWorld(5, 20, 3.0), 1e-9));
  }
}

TEST(CameraTest, BadFramesAreRejectedNamingTheField) {
  const auto message = [](const RgbdFrame& f) {
    const absl::Status s = ValidateFrame(f);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
    return std::string(s.message());
  };
  RgbdFrame f = BlankFrame(8, 8);
  f.depth.pop_back();
  EXPECT_NE(message(f).find("frame.depth"), std::string::npos);
  f = BlankFrame(8, 8);
  f.rgb.resize(10);
  EXPECT_NE(message(f).find("frame.rgb"), std::string::npos);
  f = BlankFrame(8, 8);
  f.extrinsic(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message(f).find("frame.extrinsic"), std::string::npos);
  f = BlankFrame(8, 8);
  f.extrinsic(1, 1) = 2.0;  // scaled
  EXPECT_NE(message(f).find("rotation"), std::string::npos);
  f = BlankFrame(8, 8);
  f.extrinsic(3, 0) = 1.0;
  EXPECT_NE(message(f).find("last row"), std::string::npos);
  f = BlankFrame(8, 8);
  f.fov_deg = 180;
  EXPECT_NE(message(f).find("frame.fov_deg"), std::string::npos);
  EXPECT_NE(message(BlankFrame(0, 8)).find("width"), std::string::npos);
  EXPECT_TRUE(ValidateFrame(BlankFrame(8, 8)).ok());
}

}  // namespace
}  // namespace ella::perception
