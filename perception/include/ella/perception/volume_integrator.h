#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/perception/camera.h"
#include "ella/perception/point_cloud.h"
#include "ella/perception/voxel_layout.h"

namespace ella::perception {

/// Turns posed RGB-D frames into voxel deltas for the server's volume grid (paper section
/// 4.1.1, volume grid layer). Keeps only a scratch table between frames, so one integrator per
/// agent thread is cheap; not thread-safe.
class VolumeIntegrator {
 public:
  struct Config {
    double voxel_size_m = 0.1;  ///< open space 0.1 m; indoor places finer (the paper's 0.025 m)
    DepthConfig depth;          ///< depth bounds of the points integrated
  };

  explicit VolumeIntegrator(const Config& config);

  /// The voxels the frame's points fall in, with hit counts and mean colours. With `keep`
  /// (width x height values), pixels where keep[i] == 0 are left out, e.g. dynamic objects'
  /// masks. INVALID_ARGUMENT for a bad frame.
  absl::StatusOr<VoxelDelta> Integrate(const RgbdFrame& frame,
                                       const std::vector<uint8_t>* keep = nullptr);

  const Config& config() const { return config_; }

 private:
  struct Slot {
    uint64_t key = 0;  ///< packed voxel coordinates + 1; 0 marks an empty slot
    uint32_t hits = 0;
    uint32_t r = 0, g = 0, b = 0;
  };
  void Add(uint64_t key, const uint8_t* rgb);
  void Grow();

  Config config_;
  std::vector<Slot> table_;     ///< open addressing, linear probing, power-of-two size
  std::vector<uint32_t> used_;  ///< slots filled by the current frame
  size_t last_voxels_ = 0;      ///< distinct voxels of the previous frame
};

}  // namespace ella::perception
