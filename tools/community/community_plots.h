#pragma once

// The plots of a community run, drawn with OpenCV (no Python, no gnuplot): how the party news
// spread, and each agent's memory bytes over simulated time. The explored maps come from the
// memory server itself (GetOccupancyMap renders them), see community_run.cc.
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "nlohmann/json.hpp"

namespace ella::community {

struct Series {
  std::string name;
  std::vector<std::pair<double, double>> points;  ///< (x, y), by ascending x
};

struct Chart {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  bool steps = false;  ///< drawn as a step function (counts), else as lines
};

/// Draws the charts one under another into one PNG; INTERNAL when it cannot be written.
absl::Status WriteCharts(const std::vector<Chart>& charts, const std::string& path);

/// Agents who know of each party vs hours since the evaluation began (the report's
/// evaluation_report.parties[].informed); no chart without an Influence Battle.
std::vector<Chart> NewsCharts(const nlohmann::json& report);
/// Episodic, semantic and spatial kilobytes per agent vs simulated hours (memory_timeline).
std::vector<Chart> MemoryCharts(const nlohmann::json& report);

}  // namespace ella::community
