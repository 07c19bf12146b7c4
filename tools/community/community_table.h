#pragma once

// The paper's Table 1 here: communities over towns, seeds and memory modes, each lived through
// stage 1 and then each evaluation, and their metrics averaged over seeds.
#include <atomic>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "community_run.h"
#include "town_generator.h"

namespace ella::community {

struct TableConfig {
  std::string out_dir;                    ///< table.md, table.csv, runs.csv and runs/
  std::vector<sim::TownPreset> towns;     ///< each generated from its preset and a seed
  int seeds = 1;                          ///< seeds 1..N per town
  std::vector<std::string> memory_modes;  ///< ella, generative-agents, coela
  /// Evaluations per community: influence_battle, leadership_quest; several share one stage 1.
  std::vector<std::string> evaluations;
  CommunityConfig run;  ///< everything else of each run (hours, agents, camera, ...)
};

/// Runs every community of the grid in turn (one at a time: each uses the whole machine) and
/// writes the tables; stopped by `*stop`, it writes the tables of the runs that finished.
absl::Status RunTable(const TableConfig& config, const std::atomic<bool>* stop);

}  // namespace ella::community
