#include "frame_files.h"

#include <fstream>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"
#include "town_map.h"

namespace ella::sim {
namespace {

/// Portable float map: a little-endian single-channel PFM, rows stored bottom to top.
absl::Status WritePfm(const std::vector<float>& values, int width, int height,
                      const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  out << "Pf\n" << width << " " << height << "\n-1.0\n";
  for (int row = height - 1; row >= 0; --row) {
    out.write(reinterpret_cast<const char*>(values.data() + static_cast<size_t>(row) * width),
              static_cast<std::streamsize>(sizeof(float) * width));
  }
  return out ? absl::OkStatus() : absl::UnavailableError("cannot write " + path);
}

}  // namespace

absl::Status WriteFrameFiles(const std::string& dir, const std::string& stem, const Frame& frame,
                             const FrameInfo& info) {
  nlohmann::json meta{{"agent", info.agent},      {"step", info.step},
                      {"time", info.time},        {"place", info.place},
                      {"width", frame.width},     {"height", frame.height},
                      {"fov_deg", frame.fov_deg}, {"extrinsic", frame.extrinsics},
                      {"axes", "opencv"},         {"extrinsic_kind", "camera_to_world"}};
  if (!frame.rgb.empty()) {
    const std::string rgb = stem + ".png";
    RETURN_IF_ERROR(WriteRgbPng(frame.rgb, frame.width, frame.height, dir + "/" + rgb));
    meta["rgb"] = rgb;
  }
  if (!frame.depth.empty()) {
    const std::string depth = stem + ".depth.pfm";
    RETURN_IF_ERROR(WritePfm(frame.depth, frame.width, frame.height, dir + "/" + depth));
    meta["depth"] = depth;
  }
  const std::string path = absl::StrCat(dir, "/", stem, ".json");
  std::ofstream out(path);
  out << meta.dump(1) << "\n";
  return out ? absl::OkStatus() : absl::UnavailableError("cannot write " + path);
}

}  // namespace ella::sim
