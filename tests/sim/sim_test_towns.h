// Small hand-made towns with known geometry for the simulator's tests.
#pragma once

#include "town.h"

namespace ella::sim::testing {

// The characters of TinyTown, by index.
inline constexpr int kAnn = 0, kBob = 1;

// A 100 m town: one east-west street along y = 50; a store "Corner Market" (x 40..50, y 60..70,
// door at (45, 59)) selling cake (price 10, stock 2) and tea (price 3, stock 5); a home "Elm
// House" (x 60..70, y 30..40, door at (65, 41)); a generic wall (x 20..22, y 40..60, 6 m high).
// Characters: Ann (cash 15) and Bob (cash 100), both living at Elm House, group "Club" meeting
// at Corner Market.
inline Town TinyTown() {
  Town t;
  t.name = "tiny";
  t.size_m = 100;
  t.streets.push_back({"Main Street", {5, 50}, {95, 50}, 8});
  Building store{"Corner Market", {{40, 60}, {50, 70}}, 8, 0, {200, 100, 100}, {45, 59}, 0};
  Building home{"Elm House", {{60, 30}, {70, 40}}, 12, 1, {220, 200, 120}, {65, 41}, 1};
  Building wall{"Wall", {{20, 40}, {22, 60}}, 6, 2, {150, 150, 150}, {23, 50}, -1};
  t.buildings = {store, home, wall};
  Place market{"Corner Market", PlaceType::kStores, 0, "a store", {{"cake", 10, 2}, {"tea", 3, 5}}};
  Place house{"Elm House", PlaceType::kAccommodation, 1, "a home", {}};
  t.places = {market, house};
  t.groups.push_back({"Club", "a club", "Corner Market", {"Ann", "Bob"}});
  Character ann;
  ann.name = "Ann";
  ann.cash = 15;
  ann.residence = "Elm House";
  ann.group = "Club";
  Character bob = ann;
  bob.name = "Bob";
  bob.cash = 100;
  t.characters = {ann, bob};
  return t;
}

}  // namespace ella::sim::testing
