#include "ella/perception/camera.h"

#include <Eigen/LU>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"

namespace ella::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// The camera-to-world pose in OpenCV axes, from whichever convention the frame uses.
Eigen::Matrix4d CameraToWorldOpenCv(const RgbdFrame& frame) {
  Eigen::Matrix4d pose = frame.extrinsic;
  if (frame.extrinsic_kind == ExtrinsicKind::kWorldToCamera) pose = pose.inverse().eval();
  if (frame.axes == CameraAxes::kOpenGl) {
    // An OpenCV camera-frame point maps to OpenGL axes by negating y and z.
    Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
    flip(1, 1) = -1.0;
    flip(2, 2) = -1.0;
    pose = pose * flip;
  }
  return pose;
}

}  // namespace

absl::Status ValidateFrame(const RgbdFrame& frame, const FrameLimits& limits) {
  if (frame.width == 0 || frame.height == 0) {
    return absl::InvalidArgumentError(absl::StrCat("frame: width and height must be positive, got ",
                                                   frame.width, "x", frame.height));
  }
  if (frame.width > limits.max_side || frame.height > limits.max_side) {
    return absl::InvalidArgumentError(absl::StrCat("frame: ", frame.width, "x", frame.height,
                                                   " exceeds ", limits.max_side,
                                                   " pixels per side"));
  }
  const size_t pixels = static_cast<size_t>(frame.width) * frame.height;
  if (frame.depth.size() != pixels) {
    return absl::InvalidArgumentError(absl::StrCat("frame.depth: expected ", pixels, " values for ",
                                                   frame.width, "x", frame.height, ", got ",
                                                   frame.depth.size()));
  }
  if (!frame.rgb.empty() && frame.rgb.size() != pixels * 3) {
    return absl::InvalidArgumentError(absl::StrCat("frame.rgb: expected ", pixels * 3,
                                                   " bytes for ", frame.width, "x", frame.height,
                                                   ", got ", frame.rgb.size()));
  }
  if (!std::isfinite(frame.fov_deg) || frame.fov_deg <= 0.0 || frame.fov_deg >= 180.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("frame.fov_deg: must be in (0, 180), got ", frame.fov_deg));
  }
  if (!frame.extrinsic.allFinite()) {
    return absl::InvalidArgumentError("frame.extrinsic: contains NaN or infinity");
  }
  const Eigen::RowVector4d last_row = frame.extrinsic.row(3);
  if ((last_row - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    return absl::InvalidArgumentError("frame.extrinsic: last row must be (0, 0, 0, 1)");
  }
  const Eigen::Matrix3d rotation = frame.extrinsic.block<3, 3>(0, 0);
  const double orthogonality =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > limits.rigidity_tolerance ||
      std::abs(rotation.determinant() - 1.0) > limits.rigidity_tolerance) {
    return absl::InvalidArgumentError(
        "frame.extrinsic: the rotation part is not a proper rotation (scaled, sheared or "
        "mirrored)");
  }
  return absl::OkStatus();
}

absl::StatusOr<PinholeCamera> PinholeCamera::FromFrame(const RgbdFrame& frame,
                                                       const FrameLimits& limits) {
  RETURN_IF_ERROR(ValidateFrame(frame, limits));
  return PinholeCamera(frame.width, frame.height, frame.fov_deg, CameraToWorldOpenCv(frame));
}

PinholeCamera::PinholeCamera(uint32_t width, uint32_t height, double fov_deg,
                             const Eigen::Matrix4d& camera_to_world_opencv)
    : width_(width),
      height_(height),
      focal_(0.5 * height / std::tan(0.5 * fov_deg * kPi / 180.0)),
      cx_(0.5 * width),
      cy_(0.5 * height),
      camera_to_world_(camera_to_world_opencv) {}

Eigen::Vector3d PinholeCamera::PixelToCamera(uint32_t u, uint32_t v, double depth) const {
  return {(u + 0.5 - cx_) / focal_ * depth, (v + 0.5 - cy_) / focal_ * depth, depth};
}

Eigen::Vector3d PinholeCamera::PixelToWorld(uint32_t u, uint32_t v, double depth) const {
  return camera_to_world_.block<3, 3>(0, 0) * PixelToCamera(u, v, depth) +
         camera_to_world_.block<3, 1>(0, 3);
}

std::optional<Eigen::Vector2d> PinholeCamera::WorldToPixel(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d p =
      camera_to_world_.block<3, 3>(0, 0).transpose() * (world - camera_to_world_.block<3, 1>(0, 3));
  if (p.z() <= 0.0) return std::nullopt;
  return Eigen::Vector2d(cx_ + focal_ * p.x() / p.z(), cy_ + focal_ * p.y() / p.z());
}

}  // namespace ella::perception
