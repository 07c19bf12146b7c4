#include "frame_input.h"

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"
#include "values.h"

namespace ella::tools {
namespace {

using Json = nlohmann::json;

/// A single-channel PFM ("Pf"), either byte order, rows bottom to top.
absl::StatusOr<std::vector<float>> ReadPfm(const std::string& path, uint32_t width,
                                           uint32_t height) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  std::string magic;
  uint64_t w = 0, h = 0;
  double scale = 0;
  in >> magic >> w >> h >> scale;
  in.get();  // the one whitespace byte before the data
  if (!in || magic != "Pf") {
    return absl::InvalidArgumentError(absl::StrCat(path, ": not a single-channel PFM"));
  }
  if (w != width || h != height) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": ", w, "x", h, " pixels, but the frame is ", width, "x", height));
  }
  std::vector<float> values(static_cast<size_t>(w) * h);
  for (uint64_t row = h; row-- > 0;) {
    in.read(reinterpret_cast<char*>(values.data() + row * w),
            static_cast<std::streamsize>(sizeof(float) * w));
  }
  if (!in) return absl::InvalidArgumentError(absl::StrCat(path, ": truncated"));
  const bool little_endian_file = scale < 0;
  constexpr bool kLittleEndianHost = std::endian::native == std::endian::little;
  if (little_endian_file != kLittleEndianHost) {
    for (float& v : values) {
      uint32_t bits;
      std::memcpy(&bits, &v, 4);
      bits = __builtin_bswap32(bits);
      std::memcpy(&v, &bits, 4);
    }
  }
  return values;
}

}  // namespace

absl::StatusOr<FrameFile> ReadFrameFile(const std::string& json_path) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(json_path));
  const Json meta = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  const auto bad = [&](absl::string_view field, absl::string_view what) {
    return absl::InvalidArgumentError(absl::StrCat(json_path, ": ", field, ": ", what));
  };
  if (!meta.is_object()) return bad("json", "expected an object");
  FrameFile out;
  perception::RgbdFrame& frame = out.frame;
  for (const char* field : {"width", "height"}) {
    if (!meta.contains(field) || !meta[field].is_number_unsigned() || meta[field] == 0) {
      return bad(field, "a positive integer is required");
    }
  }
  frame.width = meta["width"].get<uint32_t>();
  frame.height = meta["height"].get<uint32_t>();
  if (!meta.contains("fov_deg") || !meta["fov_deg"].is_number()) {
    return bad("fov_deg", "a number is required");
  }
  frame.fov_deg = meta["fov_deg"].get<double>();
  if (!meta.contains("extrinsic") || !meta["extrinsic"].is_array() ||
      meta["extrinsic"].size() != 16) {
    return bad("extrinsic", "16 numbers (row-major 4x4) are required");
  }
  for (int i = 0; i < 16; ++i) {
    if (!meta["extrinsic"][i].is_number()) return bad("extrinsic", "16 numbers are required");
    frame.extrinsic(i / 4, i % 4) = meta["extrinsic"][i].get<double>();
  }
  const std::string axes = meta.value("axes", "opencv");
  if (axes != "opencv" && axes != "opengl") return bad("axes", "opencv or opengl");
  frame.axes = axes == "opencv" ? perception::CameraAxes::kOpenCv : perception::CameraAxes::kOpenGl;
  const std::string kind = meta.value("extrinsic_kind", "camera_to_world");
  if (kind != "camera_to_world" && kind != "world_to_camera") {
    return bad("extrinsic_kind", "camera_to_world or world_to_camera");
  }
  frame.extrinsic_kind = kind == "camera_to_world" ? perception::ExtrinsicKind::kCameraToWorld
                                                   : perception::ExtrinsicKind::kWorldToCamera;
  if (meta.contains("place") && meta["place"].is_string()) out.place = meta["place"];
  const std::filesystem::path base = std::filesystem::path(json_path).parent_path();
  if (!meta.contains("depth") || !meta["depth"].is_string()) {
    return bad("depth", "the depth image's file name is required");
  }
  ASSIGN_OR_RETURN(
      std::vector<float> depth,
      ReadPfm((base / meta["depth"].get<std::string>()).string(), frame.width, frame.height));
  frame.depth = std::move(depth);
  if (meta.contains("rgb") && meta["rgb"].is_string()) {
    const std::string path = (base / meta["rgb"].get<std::string>()).string();
    const cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
    if (bgr.empty()) return bad("rgb", absl::StrCat("cannot read ", path));
    if (static_cast<uint32_t>(bgr.cols) != frame.width ||
        static_cast<uint32_t>(bgr.rows) != frame.height) {
      return bad("rgb", "its size differs from width x height");
    }
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    frame.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
  }
  if (absl::Status s = perception::ValidateFrame(frame); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(json_path, ": ", s.message()));
  }
  return out;
}

}  // namespace ella::tools
