#pragma once

// Helpers shared by the spatial store's writes and queries.
#include <memory>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "core/agent_state.h"
#include "core/rocks_storage.h"
#include "ella/base/status_macros.h"
#include "ella/engine/core/agent_registry.h"
#include "ella/engine/core/limits.h"
#include "spatial/spatial_codec.h"
#include "spatial/spatial_map.h"

namespace ella::engine {

/// Calls fn(key after agent | tag, value) for each record of one tag of an agent's spatial
/// records.
template <typename Fn>
absl::Status ForEachSpatialRecord(RocksStorage* storage, uint32_t agent, char tag, Fn fn) {
  return ForEachInRange(*storage, Family::kSpatial, spatial_keys::TagBegin(agent, tag),
                        spatial_keys::TagEnd(agent, tag), "loading spatial memory", fn);
}

/// Runs fn(map) with the agent's spatial map locked for reading; NOT_FOUND when the agent is
/// absent or deleted meanwhile.
template <typename Fn>
auto ReadSpatial(const AgentRegistry& registry, absl::string_view agent_id, Fn fn)
    -> decltype(fn(std::declval<const SpatialMap&>())) {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry.Find(agent_id));
  const SpatialMap& map = MapOf(*found);
  absl::ReaderMutexLock lock(&map.mutex());
  if (map.dropped()) return AgentNotFound(agent_id);
  return fn(map);
}

/// The place's map, or NOT_FOUND naming it.
inline absl::StatusOr<const PlaceMap*> FindPlace(const SpatialMap& map, absl::string_view place)
    ABSL_SHARED_LOCKS_REQUIRED(map.mutex()) {
  const PlaceMap* found = map.FindPlace(place);
  if (found == nullptr) {
    return absl::NotFoundError(
        absl::StrCat("place \"", place, "\": no volume grid yet (integrate voxels first)"));
  }
  return found;
}

}  // namespace ella::engine
