// libFuzzer target: arbitrary bytes as an encoded image, through the size check (header only)
// and the built-in image descriptor (OpenCV decode, resize, histograms).
#include <cstddef>
#include <cstdint>

#include "ella/perception/image_descriptor.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view encoded(reinterpret_cast<const char*>(data), size);
  constexpr uint64_t kMaxPixels = 1u << 20;  // small: decompression bombs must be refused fast
  (void)ella::perception::CheckImageSize(encoded, kMaxPixels);
  (void)ella::perception::DescribeImage(encoded, kMaxPixels);
  return 0;
}
