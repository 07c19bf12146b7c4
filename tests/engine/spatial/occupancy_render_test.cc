// The occupancy map as a picture for people: colours, sampling gaps, the path and the scale.
#include "spatial/occupancy_render.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

namespace ella::engine {
namespace {

cv::Vec3b At(const cv::Mat& image, const OccupancyWindow& w, int x, int y) {
  return image.at<cv::Vec3b>(static_cast<int>(w.height) - 1 - y, x);  // +y is up
}

TEST(OccupancyRenderTest, SamplingGapsAreDrawnExploredButUnknownSpaceIsNot) {
  OccupancyWindow w;
  w.width = 300;
  w.height = 200;
  w.cell_size_m = 0.1;
  w.cells.assign(size_t{w.width} * w.height, CellState::kUnknown);
  // Explored columns three cells apart on the left (a far camera's samples), nothing on the
  // right half, one obstacle column.
  for (uint32_t y = 0; y < w.height; ++y) {
    for (uint32_t x = 0; x < 150; x += 3) w.cells[size_t{y} * w.width + x] = CellState::kFree;
    w.cells[size_t{y} * w.width + 60] = CellState::kObstacle;
  }
  const std::vector<Vec3> path = {{0.5, 15.0, 0}, {14.0, 15.0, 0}};
  absl::StatusOr<std::string> png = RenderOccupancyPng(w, path, {});
  ASSERT_TRUE(png.ok()) << png.status();
  const cv::Mat image =
      cv::imdecode(std::vector<uchar>(png->begin(), png->end()), cv::IMREAD_COLOR);
  ASSERT_EQ(image.cols, 300);
  const cv::Vec3b explored(40, 40, 220), white(255, 255, 255), black(0, 0, 0);
  EXPECT_EQ(At(image, w, 31, 100), explored);  // between two samples
  EXPECT_EQ(At(image, w, 60, 100), white);     // the obstacle stays an obstacle
  EXPECT_EQ(At(image, w, 250, 100), black);    // never seen
  const cv::Vec3b on_path = At(image, w, 70, 150);
  EXPECT_GT(on_path[1], 150);  // green
  EXPECT_LT(on_path[2], 100);
  EXPECT_GT(At(image, w, 70, 151)[1], 150);  // wider than one pixel
  // The scale bar: white pixels on a grey box in the lower left, none in the lower right.
  int bar = 0;
  for (int y = image.rows - 20; y < image.rows; ++y)
    for (int x = 0; x < 100; ++x) bar += image.at<cv::Vec3b>(y, x) == white;
  EXPECT_GT(bar, 20);
  EXPECT_EQ(image.at<cv::Vec3b>(image.rows - 8, 280), black);
}

}  // namespace
}  // namespace ella::engine
