// One rendered frame on disk, as `ella-sim run --frames DIR` writes it and `ellactl integrate`
// reads it: STEM.png (RGB), STEM.depth.pfm (z-depth in metres, 0 = no return) and STEM.json
// (what the pixels need to become world points).
#pragma once

#include <string>

#include "absl/status/status.h"
#include "renderer.h"

namespace ella::sim {

/// What STEM.json records beside the images.
struct FrameInfo {
  std::string agent;  ///< the character's name
  int64_t step = 0;
  std::string time;   ///< simulation time, RFC 3339
  std::string place;  ///< the place the agent is in, "" outdoors
};

/// Writes the frame's RGB (if rendered), depth (if rendered) and JSON under `dir`/`stem`.*.
/// The JSON has agent, step, time, place, width, height, fov_deg (vertical), extrinsic (16
/// values, row-major camera-to-world with OpenCV camera axes) and the image file names.
absl::Status WriteFrameFiles(const std::string& dir, const std::string& stem, const Frame& frame,
                             const FrameInfo& info);

}  // namespace ella::sim
