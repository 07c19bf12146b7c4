// A CPU ray caster for agents' ego views: ground with streets, textured box buildings (facade
// patterns, doors, place signs, interiors), capsule agents, items and sky. It produces RGB, exact
// z-depth and instance segmentation; the camera follows perception/camera.h's conventions
// (OpenCV axes, camera-to-world extrinsic, vertical fov, pixel centres at +0.5).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "world.h"

namespace ella::sim {

struct CameraConfig {
  int width = 128;       ///< pixels, 1..1024
  int height = 128;      ///< pixels, 1..1024
  double fov_deg = 90;   ///< vertical field of view, (0, 180)
  double pitch_deg = 0;  ///< up positive
  bool rgb = true;
  bool depth = true;
  bool segmentation = true;
  double max_distance_m = 400;  ///< farther than this is sky
};

absl::Status ValidateCamera(const CameraConfig& camera);

struct Frame {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;             ///< width * height * 3, empty if not asked for
  std::vector<float> depth;             ///< z-depth in metres, 0 where sky
  std::vector<int32_t> segmentation;    ///< instance ids (SegmentIds), 0 where sky
  std::array<double, 16> extrinsics{};  ///< row-major camera-to-world
  double fov_deg = 0;
};

// Stable instance ids: they name the same thing in every frame of a run.
struct SegmentIds {
  static constexpr int32_t kGround = 1;
  static constexpr int32_t kStreet = 2;
  static int32_t Agent(int agent) { return 100 + agent; }
  static int32_t Building(int building) { return 10000 + building; }
  static int32_t Item(int64_t item) { return 1000000 + static_cast<int32_t>(item); }
};

struct SegmentLabel {
  int32_t id = 0;
  std::string type;  ///< ground, street, building, agent, item
  std::string name;
};

class Renderer {
 public:
  explicit Renderer(const World& world);

  // What `agent` sees now. Thread-safe for concurrent calls while the world is not stepping.
  Frame Render(int agent, const CameraConfig& camera) const;
  // The (type, name) of each id present in the frame's segmentation, ascending.
  std::vector<SegmentLabel> Labels(const Frame& frame) const;

 private:
  struct Hit;
  struct Ray;
  struct Dynamic;
  void TraceOutdoor(const Ray& ray, const std::vector<Dynamic>& dynamic, Hit& hit) const;
  void TraceIndoor(const Ray& ray, int building, const std::vector<Dynamic>& dynamic,
                   Hit& hit) const;
  void TraceDynamic(const Ray& ray, const std::vector<Dynamic>& dynamic, Hit& hit) const;
  void Shade(const Ray& ray, const Hit& hit, uint8_t* rgb) const;
  uint8_t GroundType(double x, double y) const;

  struct Box {
    double lo[3];
    double hi[3];
  };

  const World& world_;
  std::vector<Box> boxes_;  ///< per building, contiguous for the ray tests
  double max_height_m_ = 0;
  int ground_side_ = 0;
  std::vector<uint8_t> ground_;  ///< 1 m raster: 0 grass, 1 road, 2 sidewalk
};

}  // namespace ella::sim
