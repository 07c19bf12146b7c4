// Generates a town: a street network, buildings with entrances on the streets, places of the six
// types, stores with inventories, social groups and characters. Deterministic in the seed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "town.h"

namespace ella::sim {

// Three layouts standing in for the paper's New York, London and Detroit.
enum class TownPreset {
  kDenseGrid,  ///< regular narrow blocks of tall buildings, packed
  kOldTown,    ///< irregular street spacing, missing street segments, small low buildings
  kSprawl,     ///< wide blocks, few low buildings on big lots, much open ground
};
const char* TownPresetName(TownPreset preset);
std::optional<TownPreset> ParseTownPreset(const std::string& name);

struct GeneratorConfig {
  uint64_t seed = 1;    ///< same seed, same town
  int agents = 15;      ///< characters, 1..200
  int groups = 4;       ///< social groups, 0..agents
  double size_m = 600;  ///< the town is size x size metres, 100..3000
  TownPreset preset = TownPreset::kDenseGrid;
  std::string start_time = "2024-06-03T08:00:00";  ///< the clock at step 0
};

absl::StatusOr<Town> GenerateTown(const GeneratorConfig& config);

}  // namespace ella::sim
