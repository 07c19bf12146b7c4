// What a world is at one step, as a file: the community's first stage is lived once, saved, and
// each evaluation begins from it in a fresh simulator (the agents' memory goes on in their
// memory server's checkpoint).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "world.h"

namespace ella::sim {

struct WorldState {
  int64_t steps = 0;
  absl::Duration clock_skip = absl::ZeroDuration();  ///< nights skipped so far
  int64_t next_item_id = 1;
  std::vector<Agent> agents;  ///< one per character; `heard` is not kept (it is per step)
  std::vector<LyingItem> items;
  std::vector<std::vector<int>> stock;  ///< per place, per store item
  std::vector<Utterance> utterances;    ///< kept: conversations are counted from them
};

/// INVALID_ARGUMENT naming the field unless `state` fits `town`: one agent per character,
/// places and speakers that exist, stock shaped like the town's, finite positions and cash.
absl::Status ValidateWorldState(const WorldState& state, const Town& town);

std::string WorldStateToJson(const WorldState& state);
/// Parses and validates against `town`; INVALID_ARGUMENT naming the field otherwise.
absl::StatusOr<WorldState> WorldStateFromJson(const std::string& text, const Town& town);
absl::Status SaveWorldState(const WorldState& state, const std::string& path);
absl::StatusOr<WorldState> LoadWorldState(const std::string& path, const Town& town);

}  // namespace ella::sim
