#pragma once

// What a community run leaves in its output directory: report.json (the simulator's evaluation
// report, per-agent memory sizes and call counts) and summary.md (the paper's table layout).
#include <string>
#include <vector>

#include "nlohmann/json.hpp"

namespace ella::community {

struct RunFacts {
  std::string town, memory_mode, evaluation;
  double hours = 0;   ///< stage 1
  int64_t steps = 0;  ///< world steps run
  double wall_s = 0;
  bool partial = false;            ///< stopped before the end
  std::string backbone = "rules";  ///< or "openai MODEL at URL"
};

/// report.json's document: the run, the evaluation's report (null without one), and per agent
/// its stats file and its memory server sizes.
nlohmann::json ReportOf(const RunFacts& run, const nlohmann::json& evaluation,
                        const nlohmann::json& agents);
/// A JSON file's document; null when it is missing or not JSON (a run stopped before writing it).
nlohmann::json ReadJsonFile(const std::string& path);
/// summary.md: the evaluation's metrics in the layout of the paper's Table 1, then per agent.
std::string SummaryOf(const nlohmann::json& report);

}  // namespace ella::community
