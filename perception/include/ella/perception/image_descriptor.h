#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "opencv2/core/mat.hpp"

namespace ella::perception {

/// Name of the built-in image descriptor recorded in an agent's embedding spec.
inline constexpr char kBuiltinImageModel[] = "ella-grid-image-v1";
/// 4 x 4 grid cells x (16 HSV colour bins + 8 gradient orientation bins).
inline constexpr uint32_t kGridImageDim = 384;

struct ImageSize {
  uint32_t width = 0;
  uint32_t height = 0;
};

/// Reads the width and height from a PNG or JPEG header without decoding the pixels, so that
/// oversized images are refused before any allocation. INVALID_ARGUMENT for any other format.
absl::StatusOr<ImageSize> ProbeImage(absl::string_view encoded);

/// ProbeImage plus the size limit: INVALID_ARGUMENT unless 0 < width x height <= max_pixels.
absl::StatusOr<ImageSize> CheckImageSize(absl::string_view encoded, uint64_t max_pixels);

/// The descriptor of decoded 8-bit BGR pixels (any size of at least 1 x 1), e.g. an object's crop.
std::vector<float> DescribePixels(const cv::Mat& bgr);

/// Offline image embedding with no model file: decodes PNG/JPEG, resizes to 128 x 128 and, on a
/// 4 x 4 grid, concatenates per cell an HSV colour histogram (hue for saturated pixels, grey
/// level otherwise) and a histogram of gradient orientations weighted by edge strength (noise-level
/// gradients ignored), takes square roots (Hellinger kernel) and L2-normalises. INVALID_ARGUMENT
/// when the bytes are not a decodable PNG/JPEG or exceed max_pixels.
absl::StatusOr<std::vector<float>> DescribeImage(absl::string_view encoded, uint64_t max_pixels);

}  // namespace ella::perception
