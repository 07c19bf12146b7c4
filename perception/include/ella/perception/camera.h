#pragma once

// Posed RGB-D frames as Virtual Community's observation gives them, and the pinhole model that
// relates their pixels to the world.
//
// Conventions (tested with synthetic frames in tests/perception/camera_test.cc):
// - World frame: right-handed, z up, metres (Virtual Community's town frame).
// - Camera frame (CameraAxes::kOpenCv, the default): x right in the image, y down, z along the
//   optical axis into the scene. CameraAxes::kOpenGl (x right, y up, looking down -z) is the
//   convention of OpenGL-style renderers and is converted by flipping y and z.
// - `extrinsic` is a rigid 4 x 4 matrix. ExtrinsicKind::kCameraToWorld (the default) means
//   p_world = extrinsic * p_camera, so its last column is the camera position in the world;
//   ExtrinsicKind::kWorldToCamera means p_camera = extrinsic * p_world (a view matrix).
// - Pixel (u, v) is column u, row v, with row 0 at the top; its centre is at (u + 0.5, v + 0.5).
// - `fov_deg` is the vertical field of view. Pixels are square: fx = fy = (height / 2) /
//   tan(fov / 2), and the principal point is the image centre.
// - `depth` is z-depth (distance along the optical axis, not along the ray) in metres; 0, a
//   negative value, NaN or infinity means no return.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace ella::perception {

enum class CameraAxes { kOpenCv, kOpenGl };
enum class ExtrinsicKind { kCameraToWorld, kWorldToCamera };

/// One posed RGB-D observation.
struct RgbdFrame {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<uint8_t> rgb;  ///< row-major, 3 bytes per pixel in R, G, B order; may be empty
  std::vector<float> depth;  ///< row-major z-depth in metres, width x height values
  double fov_deg = 90.0;     ///< vertical field of view in degrees, in (0, 180)
  Eigen::Matrix4d extrinsic = Eigen::Matrix4d::Identity();
  ExtrinsicKind extrinsic_kind = ExtrinsicKind::kCameraToWorld;
  CameraAxes axes = CameraAxes::kOpenCv;
};

/// Limits on the frames perception accepts.
struct FrameLimits {
  uint32_t max_side = 8192;          ///< pixels per side
  double rigidity_tolerance = 1e-3;  ///< allowed |R^T R - I| and |det R - 1| of the extrinsic
};

/// INVALID_ARGUMENT naming the field when sizes disagree, the pose is not finite or not rigid,
/// or the field of view is out of range.
absl::Status ValidateFrame(const RgbdFrame& frame, const FrameLimits& limits = {});

/// Pinhole camera of one frame: intrinsics from the field of view, pose as camera-to-world in
/// OpenCV axes whatever the frame's conventions.
class PinholeCamera {
 public:
  /// Validates the frame first.
  static absl::StatusOr<PinholeCamera> FromFrame(const RgbdFrame& frame,
                                                 const FrameLimits& limits = {});
  PinholeCamera(uint32_t width, uint32_t height, double fov_deg,
                const Eigen::Matrix4d& camera_to_world_opencv);

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  double focal() const { return focal_; }
  const Eigen::Matrix4d& camera_to_world() const { return camera_to_world_; }
  Eigen::Vector3d position() const { return camera_to_world_.block<3, 1>(0, 3); }

  /// The camera-frame point at z-depth `depth` through the centre of pixel (u, v).
  Eigen::Vector3d PixelToCamera(uint32_t u, uint32_t v, double depth) const;
  /// The same point in the world frame.
  Eigen::Vector3d PixelToWorld(uint32_t u, uint32_t v, double depth) const;
  /// Continuous pixel coordinates of a world point; nullopt behind the camera.
  std::optional<Eigen::Vector2d> WorldToPixel(const Eigen::Vector3d& world) const;

 private:
  uint32_t width_;
  uint32_t height_;
  double focal_;
  double cx_;
  double cy_;
  Eigen::Matrix4d camera_to_world_;
};

}  // namespace ella::perception
