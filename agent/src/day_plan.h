#pragma once

// The day's schedule with its departures: each activity is left for in time to arrive at its
// start, the walk estimated from the agent's own map (PlanPath length at walking speed) from
// where the previous activity is (paper: leaving in time to arrive at the start).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absl/time/time.h"
#include "ella/agent/backbone.h"
#include "seed.h"

namespace ella::agent {

struct PlannedActivity {
  Activity activity;
  absl::Time leave_at;  ///< start minus the walk there and a margin
  double walk_s = 0;    ///< the estimated walk
};

/// Where a place is; nothing when the agent does not know.
using LocateFn = std::function<std::optional<PlaceLocation>(const std::string& place)>;
/// Seconds to walk from a point to a place.
using WalkFn = std::function<double(double x, double y, const PlaceLocation& to)>;

/// Departures for `activities`, the first walked from (x, y).
std::vector<PlannedActivity> PlanDepartures(const std::vector<Activity>& activities, double x,
                                            double y, const LocateFn& locate, const WalkFn& walk,
                                            absl::Duration margin);

/// The activity the agent should be at or on its way to at `now`: the last one it has had to
/// leave for that has not ended; nothing before the first departure.
const PlannedActivity* Current(const std::vector<PlannedActivity>& day, absl::Time now);

}  // namespace ella::agent
