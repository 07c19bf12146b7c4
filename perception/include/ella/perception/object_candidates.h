#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/perception/camera.h"
#include "ella/perception/point_cloud.h"

namespace ella::perception {

/// Labelled masks <m_i, tag_i> of one frame (paper section 4.1.1, object layer): a label image,
/// as a simulator's ground-truth segmentation gives it (the paper's oracle perception) or as a
/// detector's masks rasterised into one, and the tag of each label of interest.
struct LabelledMasks {
  std::vector<uint32_t> labels;          ///< width x height, row-major; 0 = no object
  std::map<uint32_t, std::string> tags;  ///< label -> tag; labels not listed are ignored
};

/// One object seen in one frame, in world coordinates.
struct ObjectCandidate {
  uint32_t label = 0;
  std::string tag;
  std::vector<Eigen::Vector3f> points;  ///< one per occupied voxel of CandidateConfig's size
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  Eigen::Vector3f bbox_min = Eigen::Vector3f::Zero();
  Eigen::Vector3f bbox_max = Eigen::Vector3f::Zero();
  std::vector<float> feature;  ///< visual feature of the crop, unit length
  uint32_t pixel_count = 0;    ///< mask pixels with a valid depth
};

struct CandidateConfig {
  DepthConfig depth;            ///< depth bounds of the mask's points
  double voxel_size_m = 0.05;   ///< the point set is downsampled to this (ConceptGraphs: 0.025)
  uint32_t min_pixels = 20;     ///< masks with fewer valid-depth pixels are too far or too small
  size_t max_points = 4096;     ///< evenly thinned beyond this, bounding what one object stores
  uint32_t crop_margin_px = 4;  ///< context around the mask's bounding box in the crop
  /// A tagged label without pixels is an error by default (a detector never returns an empty
  /// mask); set when passing a simulator's whole label table, most of which is out of view.
  bool allow_absent_labels = false;
};

/// Computes a visual feature from an 8-bit BGR crop; a real model (CLIP behind an HTTP
/// endpoint, say) fits behind the same signature.
using CropDescriber = std::function<absl::StatusOr<std::vector<float>>(const cv::Mat& bgr)>;

/// The built-in describer: DescribePixels of image_descriptor.h.
CropDescriber BuiltinCropDescriber();

/// One candidate per tagged label with at least min_pixels valid pixels, by ascending label.
/// INVALID_ARGUMENT for a bad frame, a frame without RGB, a label image of the wrong size, or a
/// tagged label that covers no pixel (an empty mask) unless allow_absent_labels.
absl::StatusOr<std::vector<ObjectCandidate>> ExtractObjectCandidates(
    const RgbdFrame& frame, const LabelledMasks& masks, const CandidateConfig& config,
    const CropDescriber& describe = BuiltinCropDescriber());

}  // namespace ella::perception
