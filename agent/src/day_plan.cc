#include "day_plan.h"

namespace ella::agent {

std::vector<PlannedActivity> PlanDepartures(const std::vector<Activity>& activities, double x,
                                            double y, const LocateFn& locate, const WalkFn& walk,
                                            absl::Duration margin) {
  std::vector<PlannedActivity> day;
  std::optional<PlaceLocation> from = PlaceLocation{"", x, y};
  std::string from_place;
  for (const Activity& a : activities) {
    PlannedActivity p{a, a.start, 0};
    std::optional<PlaceLocation> to = locate(a.place);
    if (to && from && a.place != from_place) {
      p.walk_s = walk(from->x, from->y, *to);
      if (p.walk_s > 0) p.leave_at = a.start - absl::Seconds(p.walk_s) - margin;
    }
    if (to) from = to;
    from_place = a.place;
    day.push_back(std::move(p));
  }
  return day;
}

const PlannedActivity* Current(const std::vector<PlannedActivity>& day, absl::Time now) {
  const PlannedActivity* current = nullptr;
  for (const PlannedActivity& p : day) {
    if (p.leave_at <= now && now < p.activity.end) current = &p;
  }
  return current;
}

}  // namespace ella::agent
