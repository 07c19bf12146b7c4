#include "ella/perception/image_descriptor.h"

#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"

namespace ella::perception {
namespace {

constexpr int kWorkingSize = 128;  ///< pixels per side after resizing: detail beyond is noise here
constexpr int kGrid = 4;           ///< cells per side: coarse layout (sky above, street below)
// Colour: hue is meaningless for greyish pixels, so saturated pixels vote for one of 6 hues x 2
// saturation levels and the others for one of 4 grey levels.
constexpr int kHueBins = 6;
constexpr int kSaturationBins = 2;
constexpr int kGreyBins = 4;
constexpr int kMinSaturation = 64;  ///< of 255: below this a pixel counts as grey
constexpr int kColourBins = kHueBins * kSaturationBins + kGreyBins;
constexpr int kOrientationBins = 8;  ///< unsigned gradient direction over 180 degrees
/// Sobel responses below this are sensor noise (uniform +-6 noise gives a response of ~13 std).
constexpr float kMinGradient = 64.0f;
/// Scales summed gradient magnitude per pixel to the range of the colour fractions.
constexpr float kGradientNormaliser = 64.0f;
static_assert(kGrid * kGrid * (kColourBins + kOrientationBins) == kGridImageDim);

uint32_t ReadBigEndian(absl::string_view bytes, size_t offset, size_t width) {
  uint32_t v = 0;
  for (size_t i = 0; i < width; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[offset + i]);
  return v;
}

absl::StatusOr<ImageSize> ProbePng(absl::string_view b) {
  // Signature (8) + IHDR length (4) + "IHDR" (4) + width (4) + height (4).
  if (b.size() < 24 || b.substr(12, 4) != "IHDR") {
    return absl::InvalidArgumentError("truncated PNG header");
  }
  return ImageSize{ReadBigEndian(b, 16, 4), ReadBigEndian(b, 20, 4)};
}

bool IsStartOfFrame(unsigned char marker) {
  return marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
}

absl::StatusOr<ImageSize> ProbeJpeg(absl::string_view b) {
  size_t pos = 2;  // after SOI
  while (pos + 4 <= b.size()) {
    if (static_cast<unsigned char>(b[pos]) != 0xFF) break;
    const unsigned char marker = static_cast<unsigned char>(b[pos + 1]);
    if (marker == 0xFF) {  // fill byte
      ++pos;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // markers without a length
      pos += 2;
      continue;
    }
    const uint32_t length = ReadBigEndian(b, pos + 2, 2);
    if (length < 2) break;
    if (IsStartOfFrame(marker)) {
      if (pos + 9 > b.size()) break;
      return ImageSize{ReadBigEndian(b, pos + 7, 2), ReadBigEndian(b, pos + 5, 2)};
    }
    if (marker == 0xDA) break;  // scan data before any frame header
    pos += 2 + length;
  }
  return absl::InvalidArgumentError("JPEG without a readable frame header");
}

/// Appends the colour and orientation histograms of one grid cell, each summing to 1.
void DescribeCell(const cv::Mat& hsv, const cv::Mat& magnitude, const cv::Mat& angle,
                  const cv::Rect& cell, std::vector<float>& out) {
  std::array<float, kColourBins> colour{};
  std::array<float, kOrientationBins> orientation{};
  for (int y = cell.y; y < cell.y + cell.height; ++y) {
    const cv::Vec3b* hsv_row = hsv.ptr<cv::Vec3b>(y);
    const float* mag_row = magnitude.ptr<float>(y);
    const float* ang_row = angle.ptr<float>(y);
    for (int x = cell.x; x < cell.x + cell.width; ++x) {
      const cv::Vec3b& px = hsv_row[x];  // OpenCV 8-bit HSV: H in [0,180), S and V in [0,256)
      if (px[1] >= kMinSaturation) {
        // Soft, circular hue binning: a hue on a bin boundary splits its vote, so slight noise
        // does not flip a whole surface from one bin to the next.
        const float position = static_cast<float>(px[0]) * kHueBins / 180.0f - 0.5f;
        const float lower = std::floor(position);
        const float upper_share = position - lower;
        const int h0 = (static_cast<int>(lower) + kHueBins) % kHueBins;
        const int h1 = (h0 + 1) % kHueBins;
        const int s = std::min(kSaturationBins - 1,
                               (px[1] - kMinSaturation) * kSaturationBins / (256 - kMinSaturation));
        const int bin0 = h0 * kSaturationBins + s;
        const int bin1 = h1 * kSaturationBins + s;
        colour[static_cast<size_t>(bin0)] += 1.0f - upper_share;
        colour[static_cast<size_t>(bin1)] += upper_share;
      } else {
        const int grey_bin = kHueBins * kSaturationBins + px[2] * kGreyBins / 256;
        colour[static_cast<size_t>(grey_bin)] += 1.0f;
      }
      if (mag_row[x] < kMinGradient) continue;
      const float unsigned_angle = std::fmod(ang_row[x], 180.0f);
      const int o = std::min(kOrientationBins - 1,
                             static_cast<int>(unsigned_angle * kOrientationBins / 180.0f));
      orientation[static_cast<size_t>(o)] += mag_row[x];
    }
  }
  const float pixels = static_cast<float>(cell.area());
  // Square roots (the Hellinger kernel, as in RootSIFT): cosine then compares histograms by
  // their overlap instead of letting the one dominant bin of a background cell decide.
  for (float c : colour) out.push_back(std::sqrt(c / pixels));
  for (float o : orientation) out.push_back(std::sqrt(o / (pixels * kGradientNormaliser)));
}

}  // namespace

absl::StatusOr<ImageSize> ProbeImage(absl::string_view encoded) {
  static constexpr absl::string_view kPngSignature("\x89PNG\r\n\x1a\n", 8);
  if (encoded.substr(0, 8) == kPngSignature) return ProbePng(encoded);
  if (encoded.size() >= 3 && static_cast<unsigned char>(encoded[0]) == 0xFF &&
      static_cast<unsigned char>(encoded[1]) == 0xD8) {
    return ProbeJpeg(encoded);
  }
  return absl::InvalidArgumentError("not a PNG or JPEG image");
}

absl::StatusOr<ImageSize> CheckImageSize(absl::string_view encoded, uint64_t max_pixels) {
  ASSIGN_OR_RETURN(ImageSize size, ProbeImage(encoded));
  const uint64_t pixels = static_cast<uint64_t>(size.width) * size.height;
  if (pixels == 0) return absl::InvalidArgumentError("image has zero width or height");
  if (pixels > max_pixels) {
    return absl::InvalidArgumentError(absl::StrCat("image of ", size.width, "x", size.height,
                                                   " pixels exceeds the limit of ", max_pixels));
  }
  return size;
}

std::vector<float> DescribePixels(const cv::Mat& bgr) {
  cv::Mat small, hsv, gray, gx, gy, magnitude, angle;
  cv::resize(bgr, small, cv::Size(kWorkingSize, kWorkingSize), 0, 0, cv::INTER_AREA);
  cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);
  cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
  cv::Sobel(gray, gx, CV_32F, 1, 0);
  cv::Sobel(gray, gy, CV_32F, 0, 1);
  cv::cartToPolar(gx, gy, magnitude, angle, /*angleInDegrees=*/true);

  std::vector<float> out;
  out.reserve(kGridImageDim);
  constexpr int kCell = kWorkingSize / kGrid;
  for (int gy_cell = 0; gy_cell < kGrid; ++gy_cell) {
    for (int gx_cell = 0; gx_cell < kGrid; ++gx_cell) {
      DescribeCell(hsv, magnitude, angle, cv::Rect(gx_cell * kCell, gy_cell * kCell, kCell, kCell),
                   out);
    }
  }
  double norm = 0.0;
  for (float v : out) norm += static_cast<double>(v) * v;
  const float inv = static_cast<float>(1.0 / std::sqrt(norm));  // colour bins sum to 1: norm > 0
  for (float& v : out) v *= inv;
  return out;
}

absl::StatusOr<std::vector<float>> DescribeImage(absl::string_view encoded, uint64_t max_pixels) {
  RETURN_IF_ERROR(CheckImageSize(encoded, max_pixels).status());
  try {
    const cv::Mat raw(1, static_cast<int>(encoded.size()), CV_8UC1,
                      const_cast<char*>(encoded.data()));
    const cv::Mat bgr = cv::imdecode(raw, cv::IMREAD_COLOR);
    if (bgr.empty()) return absl::InvalidArgumentError("image could not be decoded");
    return DescribePixels(bgr);
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("image could not be decoded: ", e.what()));
  }
}

}  // namespace ella::perception
