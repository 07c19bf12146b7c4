#include "ella/perception/image_descriptor.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ella/engine/episodic/retrieval.h"
#include "test_images.h"

namespace ella::perception {
namespace {

using ::ella::testing::MakeSceneImage;
constexpr uint64_t kManyPixels = 1u << 24;

TEST(ImageDescriptorTest, DescribesPngAndJpegAsUnitVectors) {
  for (const char* format : {".png", ".jpg"}) {
    const std::string image = MakeSceneImage(160, 120, 0, 0, 255, 20, 70, format);
    absl::StatusOr<std::vector<float>> d = DescribeImage(image, kManyPixels);
    ASSERT_TRUE(d.ok()) << format << ": " << d.status();
    ASSERT_EQ(d->size(), kGridImageDim);
    double norm = 0;
    for (float v : *d) norm += static_cast<double>(v) * v;
    EXPECT_NEAR(std::sqrt(norm), 1.0, 1e-5) << format;
  }
}

TEST(ImageDescriptorTest, IsDeterministic) {
  const std::string image = MakeSceneImage(64, 64, 0, 200, 200, 10, 40);
  EXPECT_EQ(*DescribeImage(image, kManyPixels), *DescribeImage(image, kManyPixels));
}

TEST(ImageDescriptorTest, SimilarScenesAreCloserThanDifferentOnes) {
  const auto red_left = *DescribeImage(MakeSceneImage(128, 128, 0, 0, 255, 10, 70), kManyPixels);
  const auto red_left_noisy =
      *DescribeImage(MakeSceneImage(128, 128, 0, 0, 255, 12, 72, ".jpg", 42), kManyPixels);
  const auto yellow_right =
      *DescribeImage(MakeSceneImage(128, 128, 0, 255, 255, 90, 10), kManyPixels);
  EXPECT_GT(engine::CosineSimilarity(red_left, red_left_noisy),
            engine::CosineSimilarity(red_left, yellow_right) + 0.05);
}

TEST(ImageDescriptorTest, ProbeReadsDimensionsWithoutDecoding) {
  for (const char* format : {".png", ".jpg"}) {
    absl::StatusOr<ImageSize> size = ProbeImage(MakeSceneImage(321, 123, 1, 2, 3, 0, 0, format));
    ASSERT_TRUE(size.ok()) << format << ": " << size.status();
    EXPECT_EQ(size->width, 321u);
    EXPECT_EQ(size->height, 123u);
  }
}

TEST(ImageDescriptorTest, RejectsWhatIsNotADecodablePngOrJpeg) {
  EXPECT_EQ(DescribeImage("", kManyPixels).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(DescribeImage("GIF89a....", kManyPixels).status().code(),
            absl::StatusCode::kInvalidArgument);
  std::string truncated = MakeSceneImage(64, 64, 0, 0, 255, 0, 0);
  truncated.resize(40);  // header intact, pixel data gone
  EXPECT_EQ(DescribeImage(truncated, kManyPixels).status().code(),
            absl::StatusCode::kInvalidArgument);
  std::string corrupt = MakeSceneImage(64, 64, 0, 0, 255, 0, 0, ".jpg");
  corrupt.resize(corrupt.size() / 3);
  const auto status = DescribeImage(corrupt, kManyPixels).status();
  // libjpeg may still produce a partial image from a truncated stream; it must never crash.
  EXPECT_TRUE(status.ok() || status.code() == absl::StatusCode::kInvalidArgument);
}

TEST(ImageDescriptorTest, RefusesImagesAboveThePixelLimitBeforeDecoding) {
  const std::string image = MakeSceneImage(100, 100, 0, 0, 255, 0, 0);
  EXPECT_TRUE(DescribeImage(image, 10000).ok());
  const absl::Status status = DescribeImage(image, 9999).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("limit"), absl::string_view::npos) << status;
}

}  // namespace
}  // namespace ella::perception
