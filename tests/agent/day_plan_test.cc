// Departures: an activity far away is left for in time to arrive at its start.
#include "day_plan.h"

#include <gtest/gtest.h>

namespace ella::agent {
namespace {

const absl::Time kMorning = absl::FromUnixSeconds(1717398000);  // 2024-06-03 07:00 UTC

TEST(DayPlanTest, LeavesInTimeForAFarActivity) {
  const std::vector<Activity> day = {
      {kMorning, kMorning + absl::Hours(2), "morning at home", "Home"},
      {kMorning + absl::Hours(2), kMorning + absl::Hours(4), "work", "Far Office"},
      {kMorning + absl::Hours(4), kMorning + absl::Hours(5), "lunch", "Far Office"}};
  const std::map<std::string, PlaceLocation> places = {{"Home", {"Home", 0, 0}},
                                                       {"Far Office", {"Far Office", 600, 0}}};
  const LocateFn locate = [&](const std::string& p) -> std::optional<PlaceLocation> {
    auto it = places.find(p);
    if (it == places.end()) return std::nullopt;
    return it->second;
  };
  const WalkFn walk = [](double x, double y, const PlaceLocation& to) {
    return std::hypot(to.x - x, to.y - y);  // 1 m/s
  };
  const std::vector<PlannedActivity> planned =
      PlanDepartures(day, 0, 0, locate, walk, absl::Minutes(2));
  ASSERT_EQ(planned.size(), 3u);
  EXPECT_EQ(planned[0].leave_at, kMorning);  // already there
  EXPECT_DOUBLE_EQ(planned[1].walk_s, 600);
  EXPECT_EQ(planned[1].leave_at, kMorning + absl::Hours(2) - absl::Minutes(12));
  EXPECT_EQ(planned[2].leave_at, planned[2].activity.start);  // same place: no walk

  // Before the departure the agent stays home; from it on, it is on its way to work.
  EXPECT_EQ(Current(planned, kMorning + absl::Minutes(107))->activity.place, "Home");
  EXPECT_EQ(Current(planned, kMorning + absl::Minutes(108))->activity.place, "Far Office");
}

TEST(DayPlanTest, AnUnknownPlaceIsNotWalkedTo) {
  const std::vector<Activity> day = {{kMorning, kMorning + absl::Hours(1), "visit", "Nowhere"}};
  const std::vector<PlannedActivity> planned = PlanDepartures(
      day, 0, 0, [](const std::string&) { return std::nullopt; },
      [](double, double, const PlaceLocation&) { return 1e9; }, absl::Minutes(2));
  ASSERT_EQ(planned.size(), 1u);
  EXPECT_EQ(planned[0].leave_at, kMorning);
  EXPECT_EQ(planned[0].walk_s, 0);
}

}  // namespace
}  // namespace ella::agent
