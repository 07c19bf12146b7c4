#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "ella/perception/camera.h"

namespace ella::tools {

/// A posed RGB-D frame from disk and the place it was seen in.
struct FrameFile {
  perception::RgbdFrame frame;
  std::string place;  ///< "" outdoors
};

/// Reads a frame as `ella-sim run --frames DIR` writes it: FRAME.json with width, height,
/// fov_deg, extrinsic (16 values, row-major camera-to-world), optional place, axes ("opencv"
/// or "opengl"), extrinsic_kind ("camera_to_world" or "world_to_camera"), and the file names
/// of its depth (a PFM of z-depth in metres, required) and RGB (PNG or JPEG, optional) images,
/// relative to the JSON file. Errors name the file and the field.
absl::StatusOr<FrameFile> ReadFrameFile(const std::string& json_path);

}  // namespace ella::tools
