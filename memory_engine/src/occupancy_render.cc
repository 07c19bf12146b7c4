#include "occupancy_render.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"

namespace ella::engine {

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
    cv::Mat image(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y) {
      cv::Vec3b* row = image.ptr<cv::Vec3b>(h - 1 - y);  // row 0 of the image is the largest y
      for (int x = 0; x < w; ++x) {
        const CellState s = window.cells[static_cast<size_t>(y) * window.width + x];
        row[x] = s == CellState::kUnknown ? kUnknown : s == CellState::kFree ? kExplored : kWhite;
      }
    }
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
    if (line.size() >= 2) cv::polylines(image, line, false, kPath, std::max(1, w / 400));
    std::vector<uchar> png;
    if (!cv::imencode(".png", image, png)) return absl::InternalError("PNG encoding failed");
    return std::string(png.begin(), png.end());
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("rendering the occupancy map: ", e.what()));
  }
}

}  // namespace ella::engine
