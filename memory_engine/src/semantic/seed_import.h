#pragma once

// Seed knowledge: the initial knowledge of an agent as one JSON document, in the shape Virtual
// Community's character generation gives each agent (README "Seed knowledge"):
//   {"name": "...", "description": "...", "living_place": "...",
//    "known_places": [{"name", "building", "type", "location": [x, y, z], "description"}],
//    "familiar_agents": [{"name", "description", "relation"}],
//    "groups": [{"name", "description", "place", "members": ["..."]}],
//    "knowledge": [{"subject", "predicate", "object" | "value", "text", "confidence"}]}
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/engine/semantic/semantic_types.h"

namespace ella::engine {

/// What a document becomes: nodes and items, each with the JSON path it came from.
struct SeedPlan {
  std::vector<std::pair<SemanticNode, std::string>> nodes;
  std::vector<PredicateSpec> predicates;                     ///< lives_at and meets_at, functional
  std::vector<std::pair<KnowledgeItem, std::string>> items;  ///< source kSeed, at `time`
};

/// Parses the document; INVALID_ARGUMENT naming the JSON path of what is wrong.
absl::StatusOr<SeedPlan> PlanSeedImport(absl::string_view json, TimeMicros time);

}  // namespace ella::engine
