#include "test_images.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

namespace ella::testing {

std::string MakeSceneImage(int width, int height, uint8_t box_b, uint8_t box_g, uint8_t box_r,
                           int box_x, int box_y, const std::string& format, uint32_t noise_seed) {
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(235, 206, 135));  // sky blue (BGR)
  cv::rectangle(image, cv::Rect(0, height / 2, width, height - height / 2), cv::Scalar(60, 120, 60),
                cv::FILLED);  // grass
  cv::rectangle(image, cv::Rect(box_x, box_y, width / 4, height / 4),
                cv::Scalar(box_b, box_g, box_r), cv::FILLED);
  if (noise_seed != 0) {
    std::mt19937 rng(noise_seed);
    std::uniform_int_distribution<int> delta(-6, 6);
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        for (int c = 0; c < 3; ++c) {
          image.at<cv::Vec3b>(y, x)[c] =
              cv::saturate_cast<uint8_t>(image.at<cv::Vec3b>(y, x)[c] + delta(rng));
        }
      }
    }
  }
  std::vector<uint8_t> bytes;
  cv::imencode(format, image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace ella::testing
