#pragma once

// The character's seed knowledge (paper: what Virtual Community's character generation gives
// each agent): who it is, where it lives, the places it knows with where their entrances are,
// the agents it knows and its group. Built once from GetCharacter and the town file, imported
// with ImportSeedKnowledge, and kept as facts for the memory modes that have no semantic graph.
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/agent/backbone.h"
#include "ella/sim/v1/simulator.pb.h"

namespace ella::agent {

/// A place's entrance, where the agent walks to before it enters.
struct PlaceLocation {
  std::string name;
  double x = 0, y = 0;
};

struct Seed {
  Character character;
  std::string document;          ///< the JSON document for ImportSeedKnowledge
  std::vector<KnownFact> facts;  ///< the same facts as the backbone reads them
  std::vector<PlaceLocation> places;
};

/// The predicate of a place's location: `PLACE located_at "X, Y"` (its entrance, metres).
inline constexpr const char* kLocatedAt = "located_at";
std::string LocationValue(double x, double y);
/// "X, Y" back; false for anything else.
bool ParseLocationValue(const std::string& value, double* x, double* y);

/// The character as the backbone sees it.
Character CharacterOf(const sim::v1::Character& character);

/// INVALID_ARGUMENT naming the town file's field when it cannot be read.
absl::StatusOr<Seed> SeedOf(const sim::v1::Character& character, const std::string& town_json);

}  // namespace ella::agent
