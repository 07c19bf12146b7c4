#include "ella/perception/volume_integrator.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "depth_pixels.h"
#include "ella/base/status_macros.h"

namespace ella::perception {
namespace {

size_t SlotOf(uint64_t key, size_t mask) {
  return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask;
}

uint8_t Mean(uint32_t sum, uint32_t count) {
  return static_cast<uint8_t>((sum + count / 2) / count);
}

}  // namespace

VolumeIntegrator::VolumeIntegrator(const Config& config) : config_(config) {}

void VolumeIntegrator::Grow() {
  std::vector<Slot> old(table_.size() * 2);
  old.swap(table_);
  std::vector<uint32_t> filled;
  filled.swap(used_);
  const size_t mask = table_.size() - 1;
  for (uint32_t i : filled) {
    size_t slot = SlotOf(old[i].key, mask);
    while (table_[slot].key != 0) slot = (slot + 1) & mask;
    table_[slot] = old[i];
    used_.push_back(static_cast<uint32_t>(slot));
  }
}

void VolumeIntegrator::Add(uint64_t key, const uint8_t* rgb) {
  if (2 * (used_.size() + 1) > table_.size()) Grow();  // at most half full: short probes
  const size_t mask = table_.size() - 1;
  for (size_t slot = SlotOf(key, mask);; slot = (slot + 1) & mask) {
    Slot& s = table_[slot];
    if (s.key == 0) {
      s.key = key;
      used_.push_back(static_cast<uint32_t>(slot));
    } else if (s.key != key) {
      continue;
    }
    ++s.hits;
    s.r += rgb[0];
    s.g += rgb[1];
    s.b += rgb[2];
    return;
  }
}

absl::StatusOr<VoxelDelta> VolumeIntegrator::Integrate(const RgbdFrame& frame,
                                                       const std::vector<uint8_t>* keep) {
  if (!(config_.voxel_size_m > 0.0) || !std::isfinite(config_.voxel_size_m)) {
    return absl::InvalidArgumentError(
        absl::StrCat("voxel_size_m: must be positive, got ", config_.voxel_size_m));
  }
  ASSIGN_OR_RETURN(PinholeCamera camera, PinholeCamera::FromFrame(frame));
  RETURN_IF_ERROR(CheckKeepMask(frame, keep));

  // Sized for four times the previous frame's voxels, so that it stays small enough for the
  // cache (a frame has far fewer voxels than pixels) and rarely grows mid-frame.
  size_t capacity = 1024;
  while (capacity < 4 * last_voxels_) capacity *= 2;
  if (table_.size() != capacity) table_.assign(capacity, Slot{});
  used_.clear();
  const double voxel = config_.voxel_size_m;
  ForEachDepthPixel(frame, camera, config_.depth, keep,
                    [&](uint32_t, const Eigen::Vector3d& world, const uint8_t* rgb) {
                      if (std::optional<uint64_t> key = PackedVoxelKey(world, voxel)) {
                        Add(*key, rgb);
                      }
                    });

  // Sorted by one integer: block x, y, z (18 bits each, offset to be non-negative) and the
  // local index (9 bits) order exactly as (BlockIndex, index) do, and sort far faster.
  struct Entry {
    uint64_t order;
    BlockIndex block;
    VoxelSample sample;
  };
  static_assert(kMaxVoxelCoord / kBlockSide < (int64_t{1} << 17) && kVoxelsPerBlock <= 512);
  const auto biased = [](int32_t c) { return static_cast<uint64_t>(c + (int64_t{1} << 17)); };
  last_voxels_ = used_.size();
  std::vector<Entry> entries;
  entries.reserve(used_.size());
  for (uint32_t slot : used_) {
    Slot& s = table_[slot];
    const VoxelCoord v = UnpackVoxel(s.key);
    const BlockIndex b = BlockOf(v);
    const uint16_t index = LocalIndex(v);
    entries.push_back(
        {biased(b.x) << 45 | biased(b.y) << 27 | biased(b.z) << 9 | index, b,
         VoxelSample{index, s.hits, Mean(s.r, s.hits), Mean(s.g, s.hits), Mean(s.b, s.hits)}});
    s = Slot{};  // leaves the table empty for the next frame
  }
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.order < b.order; });
  VoxelDelta delta;
  delta.voxel_size_m = voxel;
  for (const Entry& e : entries) {
    if (delta.blocks.empty() || delta.blocks.back().block != e.block) {
      delta.blocks.push_back({e.block, {}});
    }
    delta.blocks.back().voxels.push_back(e.sample);
  }
  return delta;
}

}  // namespace ella::perception
