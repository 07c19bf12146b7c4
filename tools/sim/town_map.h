// The top-down map for people: ground, streets, buildings coloured by place type (generic
// buildings grey), entrances, a legend, and optionally agents' trajectories.
#pragma once

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "town.h"

namespace ella::sim {

struct Trajectory {
  std::string agent;
  std::vector<Vec2> points;
};

struct MapConfig {
  double metres_per_pixel = 0.5;  ///< 600 m town: 1200 x 1200 pixels
  bool legend = true;
};

absl::Status WriteTownMap(const Town& town, const std::vector<Trajectory>& trajectories,
                          const MapConfig& config, const std::string& png_path);

// Trajectories as written by `ella-sim run --trajectories`: CSV step,agent,x,y,place.
absl::StatusOr<std::vector<Trajectory>> LoadTrajectories(const std::string& csv_path);

// Writes an RGB frame as PNG.
absl::Status WriteRgbPng(const std::vector<uint8_t>& rgb, int width, int height,
                         const std::string& png_path);

}  // namespace ella::sim
