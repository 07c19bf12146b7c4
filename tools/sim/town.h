// The town file: streets, buildings, places, stores, social groups and characters, with the
// fields Virtual Community's scene and character generation produce. Plain data; a town is
// loaded from and saved to JSON (docs: README "Simulator").
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "building.h"
#include "geometry.h"

namespace ella::sim {

// The six functional place types of the paper (appendix: scene generation).
enum class PlaceType { kAccommodation, kEntertainment, kFood, kOffice, kStores, kTransit };
inline constexpr int kPlaceTypeCount = 6;
const char* PlaceTypeName(PlaceType type);
std::optional<PlaceType> ParsePlaceType(const std::string& name);

// One colour per place type, shared by place signs in the renderer and the top-down map.
Rgb PlaceTypeColour(PlaceType type);

// A straight street segment; streets are what agents walk along between buildings.
struct Street {
  std::string name;
  Vec2 from;
  Vec2 to;
  double width_m = 10;
};

struct StoreItem {
  std::string name;
  double price = 1;  ///< cash per item
  int stock = 1;     ///< items on sale at the start
};

struct Place {
  std::string name;
  PlaceType type = PlaceType::kFood;
  int building = -1;  ///< index into Town::buildings
  std::string description;
  std::vector<StoreItem> items;  ///< for sale (stores)
};

struct Group {
  std::string name;
  std::string description;
  std::string meeting_place;
  std::vector<std::string> members;
};

struct Character {
  std::string name;
  int age = 30;
  std::string occupation;
  std::string values;
  std::string hobbies;
  std::string lifestyle;
  std::string community_goal;
  double cash = 100;
  std::string residence;  ///< an accommodation place; the character starts at its entrance
  std::vector<std::string> known_places;
  std::vector<std::string> familiar_agents;
  std::string group;
  Rgb shirt{200, 40, 40};
  Rgb trousers{40, 40, 120};
  std::string appearance;  ///< the colours in words, for prompts
};

struct Town {
  std::string name;
  double size_m = 600;                             ///< the town is [0, size]^2
  std::string start_time = "2024-06-03T08:00:00";  ///< the clock at step 0 (ISO 8601, no zone)
  std::vector<Street> streets;
  std::vector<Building> buildings;
  std::vector<Place> places;
  std::vector<Group> groups;
  std::vector<Character> characters;

  int FindPlace(const std::string& name) const;      ///< -1 if none
  int FindCharacter(const std::string& name) const;  ///< -1 if none
  int FindGroup(const std::string& name) const;      ///< -1 if none
};

inline constexpr size_t kMaxBuildings = 20000;  ///< per town file (also streets)
inline constexpr size_t kMaxPlaces = 5000;
inline constexpr size_t kMaxCharacters = 1000;

// Checks references and geometry: names unique, indices in range, footprints inside the town and
// disjoint, entrances outside every footprint, each character's residence an accommodation,
// and the sizes above.
absl::Status ValidateTown(const Town& town);

std::string TownToJson(const Town& town);
absl::StatusOr<Town> TownFromJson(const std::string& json);
absl::StatusOr<Town> LoadTown(const std::string& path);
absl::Status SaveTown(const Town& town, const std::string& path);

}  // namespace ella::sim
