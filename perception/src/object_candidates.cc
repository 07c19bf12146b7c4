#include "ella/perception/object_candidates.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "depth_pixels.h"
#include "ella/base/flat_key_index.h"
#include "ella/base/status_macros.h"
#include "ella/perception/image_descriptor.h"

namespace ella::perception {
namespace {

struct MaskExtent {
  uint32_t pixels = 0;
  uint32_t u_min = UINT32_MAX, v_min = UINT32_MAX, u_max = 0, v_max = 0;
};

/// The crop around a mask with a margin, as BGR pixels for the describer.
cv::Mat CropBgr(const RgbdFrame& frame, const MaskExtent& e, uint32_t margin) {
  const int u0 = static_cast<int>(e.u_min > margin ? e.u_min - margin : 0);
  const int v0 = static_cast<int>(e.v_min > margin ? e.v_min - margin : 0);
  const int u1 = static_cast<int>(std::min(e.u_max + margin, frame.width - 1));
  const int v1 = static_cast<int>(std::min(e.v_max + margin, frame.height - 1));
  const cv::Mat rgb(static_cast<int>(frame.height), static_cast<int>(frame.width), CV_8UC3,
                    const_cast<uint8_t*>(frame.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb(cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1)), bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace

CropDescriber BuiltinCropDescriber() {
  return
      [](const cv::Mat& bgr) -> absl::StatusOr<std::vector<float>> { return DescribePixels(bgr); };
}

absl::StatusOr<std::vector<ObjectCandidate>> ExtractObjectCandidates(
    const RgbdFrame& frame, const LabelledMasks& masks, const CandidateConfig& config,
    const CropDescriber& describe) {
  ASSIGN_OR_RETURN(PinholeCamera camera, PinholeCamera::FromFrame(frame));
  const size_t pixels = static_cast<size_t>(frame.width) * frame.height;
  if (masks.labels.size() != pixels) {
    return absl::InvalidArgumentError(
        absl::StrCat("masks.labels: expected ", pixels, " values, got ", masks.labels.size()));
  }
  if (frame.rgb.empty()) {
    return absl::InvalidArgumentError("frame.rgb: object candidates need the colour image");
  }
  // Dense slots by ascending label; labels come in runs along rows, so each run costs one
  // lookup (a map lookup per pixel was most of this function's time).
  std::vector<uint32_t> tagged;
  for (const auto& [label, tag] : masks.tags) tagged.push_back(label);
  uint32_t last_label = 0;
  int last_slot = -1;
  const auto slot_of = [&](uint32_t label) {
    if (label == last_label && last_slot >= 0) return last_slot;
    auto it = std::lower_bound(tagged.begin(), tagged.end(), label);
    last_label = label;
    last_slot = it != tagged.end() && *it == label ? static_cast<int>(it - tagged.begin()) : -1;
    return last_slot;
  };
  std::vector<MaskExtent> extents(tagged.size());
  for (uint32_t v = 0; v < frame.height; ++v) {
    for (uint32_t u = 0; u < frame.width; ++u) {
      const int slot = slot_of(masks.labels[static_cast<size_t>(v) * frame.width + u]);
      if (slot < 0) continue;
      MaskExtent& e = extents[slot];
      ++e.pixels;
      e.u_min = std::min(e.u_min, u), e.u_max = std::max(e.u_max, u);
      e.v_min = std::min(e.v_min, v), e.v_max = std::max(e.v_max, v);
    }
  }
  // Each mask's points go straight into its voxels, summed as DownsampleToVoxels sums a cloud's
  // (the same points to the bit): a cloud per mask, built only to be downsampled, copied every
  // point twice.
  struct MaskVoxels {
    FlatKeyIndex slot_of;
    std::vector<Eigen::Vector3d> sums;  ///< by voxel number
    std::vector<uint32_t> counts;
    uint32_t points = 0;    ///< valid-depth pixels, with or without a voxel
    uint64_t last_key = 0;  ///< the previous point's voxel (0: none; keys are never 0)
    uint32_t last_number = 0;
  };
  std::vector<MaskVoxels> voxels(tagged.size());
  for (size_t i = 0; i < tagged.size(); ++i) {
    if (extents[i].pixels == 0 && !config.allow_absent_labels) {
      return absl::InvalidArgumentError(absl::StrCat("masks.tags[", tagged[i], "] (\"",
                                                     masks.tags.at(tagged[i]),
                                                     "\"): the mask covers no pixel"));
    }
    voxels[i].slot_of.Reset(extents[i].pixels / 4);
  }

  ForEachDepthPixel(frame, camera, config.depth, nullptr,
                    [&](uint32_t pixel, const Eigen::Vector3d& world, const uint8_t*) {
                      const int slot = slot_of(masks.labels[pixel]);
                      if (slot < 0) return;
                      MaskVoxels& m = voxels[slot];
                      ++m.points;
                      // Through float, as the points of a cloud are stored.
                      const Eigen::Vector3d point = world.cast<float>().cast<double>();
                      const std::optional<uint64_t> key =
                          PackedVoxelKey(point, config.voxel_size_m);
                      if (!key) return;
                      // Neighbouring pixels of a near object often share a voxel.
                      if (*key != m.last_key) {
                        const auto [number, inserted] = m.slot_of.Insert(*key);
                        if (inserted) {
                          m.sums.emplace_back(Eigen::Vector3d::Zero());
                          m.counts.push_back(0);
                        }
                        m.last_key = *key;
                        m.last_number = number;
                      }
                      const uint32_t number = m.last_number;
                      m.sums[number] += point;
                      ++m.counts[number];
                    });

  std::vector<ObjectCandidate> out;
  for (size_t slot = 0; slot < voxels.size(); ++slot) {
    const MaskVoxels& m = voxels[slot];
    const uint32_t label = tagged[slot];
    if (m.points < config.min_pixels) continue;
    ObjectCandidate c;
    c.label = label;
    c.tag = masks.tags.at(label);
    c.pixel_count = m.points;
    const size_t stride = (m.sums.size() + config.max_points - 1) / config.max_points;
    for (size_t i = 0; i < m.sums.size(); i += std::max<size_t>(stride, 1)) {
      c.points.push_back((m.sums[i] / m.counts[i]).cast<float>());
    }
    if (c.points.empty()) continue;  // every point beyond the voxel range
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    c.bbox_min = c.bbox_max = c.points.front();
    for (const Eigen::Vector3f& p : c.points) {
      sum += p.cast<double>();
      c.bbox_min = c.bbox_min.cwiseMin(p);
      c.bbox_max = c.bbox_max.cwiseMax(p);
    }
    c.centroid = (sum / static_cast<double>(c.points.size())).cast<float>();
    try {
      ASSIGN_OR_RETURN(std::vector<float> feature,
                       describe(CropBgr(frame, extents[slot], config.crop_margin_px)));
      c.feature = std::move(feature);
    } catch (const cv::Exception& e) {
      return absl::InternalError(
          absl::StrCat("describing the crop of label ", label, ": ", e.what()));
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace ella::perception
