#include "spatial/occupancy_render.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"

namespace ella::engine {
namespace {

/// Unknown cells up to this many cells wide between explored ones are drawn explored: a
/// camera samples far ground in rows and columns a few cells apart, and the gaps between the
/// samples were seen, not unexplored. Only the picture changes, never the map.
constexpr int kSamplingGapCells = 8;

/// A bar of a round length (1, 2 or 5 times a power of ten metres) about a fifth of the
/// image wide, with its length written above it, in the lower left corner.
void DrawScaleBar(cv::Mat& image, double metres_per_pixel) {
  const double target_m = image.cols * metres_per_pixel / 5;
  const double decade = std::pow(10.0, std::floor(std::log10(target_m)));
  double length_m = decade;
  for (double step : {2.0, 5.0, 10.0}) {
    if (decade * step <= target_m) length_m = decade * step;
  }
  const int length_px = std::max(1, static_cast<int>(length_m / metres_per_pixel));
  const int thickness = std::max(2, image.rows / 150);
  const double font = std::max(0.4, image.cols / 1500.0);
  const cv::Point start(image.cols / 40 + 4, image.rows - image.rows / 40 - 4);
  const std::string label = length_m >= 1 ? absl::StrCat(static_cast<int64_t>(length_m), " m")
                                          : absl::StrCat(length_m * 100, " cm");
  int baseline = 0;
  const cv::Size text = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, font, 1, &baseline);
  // A dark box behind it, so it reads over explored and unknown cells alike.
  cv::rectangle(
      image, start + cv::Point(-4, thickness + 4),
      start + cv::Point(std::max(length_px, text.width) + 4, -text.height - 12 - thickness),
      cv::Scalar(60, 60, 60), cv::FILLED);
  cv::line(image, start, start + cv::Point(length_px, 0), cv::Scalar(255, 255, 255), thickness);
  cv::putText(image, label, start + cv::Point(0, -thickness - 6), cv::FONT_HERSHEY_SIMPLEX, font,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

}  // namespace

absl::StatusOr<std::string> RenderOccupancyPng(const OccupancyWindow& window,
                                               const std::vector<Vec3>& path,
                                               const std::vector<Building>& buildings) {
  if (window.width == 0 || window.height == 0) {
    return absl::FailedPreconditionError("the occupancy map is empty: nothing to render");
  }
  const int w = static_cast<int>(window.width), h = static_cast<int>(window.height);
  // BGR colours.
  const cv::Vec3b kUnknown(0, 0, 0), kExplored(40, 40, 220), kWhite(255, 255, 255);
  const cv::Scalar kPath(60, 200, 60);
  try {
    cv::Mat explored(h, w, CV_8U), obstacle(h, w, CV_8U);
    for (int y = 0; y < h; ++y) {
      uchar* e = explored.ptr<uchar>(h - 1 - y);  // row 0 of the image is the largest y
      uchar* o = obstacle.ptr<uchar>(h - 1 - y);
      for (int x = 0; x < w; ++x) {
        const CellState s = window.cells[static_cast<size_t>(y) * window.width + x];
        e[x] = s == CellState::kFree ? 255 : 0;
        o[x] = s == CellState::kObstacle ? 255 : 0;
      }
    }
    cv::Mat covered;
    cv::morphologyEx(explored, covered, cv::MORPH_CLOSE,
                     cv::getStructuringElement(
                         cv::MORPH_RECT, cv::Size(kSamplingGapCells + 1, kSamplingGapCells + 1)));
    cv::Mat image(h, w, CV_8UC3, cv::Scalar(kUnknown));
    image.setTo(cv::Scalar(kExplored), covered);
    image.setTo(cv::Scalar(kWhite), obstacle);
    const auto pixel = [&](double wx, double wy) {
      return cv::Point(static_cast<int>((wx - window.origin_x) / window.cell_size_m),
                       h - 1 - static_cast<int>((wy - window.origin_y) / window.cell_size_m));
    };
    for (const Building& b : buildings) {
      cv::rectangle(image, pixel(b.footprint.min_x, b.footprint.min_y),
                    pixel(b.footprint.max_x, b.footprint.max_y), cv::Scalar(kWhite), cv::FILLED);
    }
    std::vector<cv::Point> line;
    for (const Vec3& p : path) line.push_back(pixel(p.x, p.y));
    // Wide enough to see at any size: a few pixels, or 1/150 of the larger side.
    if (line.size() >= 2) {
      cv::polylines(image, line, false, kPath, std::max(3, std::max(w, h) / 150), cv::LINE_AA);
    }
    DrawScaleBar(image, window.cell_size_m);
    std::vector<uchar> png;
    if (!cv::imencode(".png", image, png)) return absl::InternalError("PNG encoding failed");
    return std::string(png.begin(), png.end());
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("rendering the occupancy map: ", e.what()));
  }
}

}  // namespace ella::engine
