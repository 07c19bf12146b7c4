#include "town.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "building_grid.h"
#include "ella/base/file.h"
#include "ella/base/status_macros.h"
#include "nlohmann/json.hpp"

namespace ella::sim {
namespace {

using nlohmann::json;

constexpr const char* kPlaceTypeNames[kPlaceTypeCount] = {
    "accommodation", "entertainment", "food", "office", "stores", "transit"};

json ToJson(Vec2 v) { return json::array({v.x, v.y}); }
json ToJson(const Rgb& c) { return json::array({c[0], c[1], c[2]}); }

// Reading with the field path in every error, e.g. "buildings[3].footprint: ...".
class Reader {
 public:
  Reader(const json& node, std::string path) : node_(node), path_(std::move(path)) {}

  const json& Field(const char* key) const {
    if (!node_.is_object()) throw Fail(path_ + ": expected an object");
    auto it = node_.find(key);
    if (it == node_.end()) throw Fail(Path(key) + ": missing");
    return *it;
  }
  bool Has(const char* key) const { return node_.is_object() && node_.contains(key); }
  std::string Path(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

  std::string String(const char* key, const std::string& fallback = "") const {
    if (!Has(key)) return fallback;
    const json& v = Field(key);
    if (!v.is_string()) throw Fail(Path(key) + ": expected a string");
    return v.get<std::string>();
  }
  double Number(const char* key, std::optional<double> fallback = std::nullopt) const {
    if (!Has(key) && fallback) return *fallback;
    const json& v = Field(key);
    if (!v.is_number()) throw Fail(Path(key) + ": expected a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw Fail(Path(key) + ": not finite");
    return d;
  }
  int Integer(const char* key, std::optional<int> fallback = std::nullopt) const {
    if (!Has(key) && fallback) return *fallback;
    const double d = Number(key);
    if (d != std::floor(d) || d < -1e9 || d > 1e9) throw Fail(Path(key) + ": expected an integer");
    return static_cast<int>(d);
  }
  Vec2 Point(const char* key) const {
    const json& v = Field(key);
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      throw Fail(Path(key) + ": expected [x, y]");
    return {v[0].get<double>(), v[1].get<double>()};
  }
  Rgb Colour(const char* key, Rgb fallback) const {
    if (!Has(key)) return fallback;
    const json& v = Field(key);
    Rgb c;
    if (!v.is_array() || v.size() != 3) throw Fail(Path(key) + ": expected [r, g, b]");
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number_integer() || v[i].get<int>() < 0 || v[i].get<int>() > 255)
        throw Fail(Path(key) + ": channels are integers 0..255");
      c[i] = static_cast<uint8_t>(v[i].get<int>());
    }
    return c;
  }
  std::vector<std::string> Strings(const char* key) const {
    std::vector<std::string> out;
    if (!Has(key)) return out;
    const json& v = Field(key);
    if (!v.is_array()) throw Fail(Path(key) + ": expected a list of strings");
    for (const json& s : v) {
      if (!s.is_string()) throw Fail(Path(key) + ": expected a list of strings");
      out.push_back(s.get<std::string>());
    }
    return out;
  }
  // Calls read(Reader) for each element of an array field.
  template <typename F>
  void Each(const char* key, F read) const {
    if (!Has(key)) return;
    const json& v = Field(key);
    if (!v.is_array()) throw Fail(Path(key) + ": expected a list");
    for (size_t i = 0; i < v.size(); ++i) read(Reader(v[i], absl::StrCat(Path(key), "[", i, "]")));
  }

  struct Error {
    std::string message;
  };

 private:
  static Error Fail(std::string message) { return {std::move(message)}; }
  const json& node_;
  std::string path_;
};

}  // namespace

Rgb PlaceTypeColour(PlaceType type) {
  static constexpr Rgb kColours[kPlaceTypeCount] = {{237, 201, 81}, {170, 90, 200}, {235, 120, 50},
                                                    {70, 130, 200}, {220, 60, 70},  {60, 170, 110}};
  return kColours[static_cast<int>(type)];
}

const char* PlaceTypeName(PlaceType type) { return kPlaceTypeNames[static_cast<int>(type)]; }

std::optional<PlaceType> ParsePlaceType(const std::string& name) {
  for (int i = 0; i < kPlaceTypeCount; ++i)
    if (name == kPlaceTypeNames[i]) return static_cast<PlaceType>(i);
  return std::nullopt;
}

int Town::FindPlace(const std::string& place_name) const {
  for (size_t i = 0; i < places.size(); ++i)
    if (places[i].name == place_name) return static_cast<int>(i);
  return -1;
}
int Town::FindCharacter(const std::string& character_name) const {
  for (size_t i = 0; i < characters.size(); ++i)
    if (characters[i].name == character_name) return static_cast<int>(i);
  return -1;
}
int Town::FindGroup(const std::string& group_name) const {
  for (size_t i = 0; i < groups.size(); ++i)
    if (groups[i].name == group_name) return static_cast<int>(i);
  return -1;
}

absl::Status ValidateTown(const Town& town) {
  auto bad = [](auto... parts) { return absl::InvalidArgumentError(absl::StrCat(parts...)); };
  if (!(town.size_m >= 20 && town.size_m <= 10000)) return bad("size_m: expected 20..10000");
  if (town.buildings.size() > kMaxBuildings || town.places.size() > kMaxPlaces ||
      town.characters.size() > kMaxCharacters || town.streets.size() > kMaxBuildings)
    return bad("at most ", kMaxBuildings, " buildings and streets, ", kMaxPlaces, " places and ",
               kMaxCharacters, " characters");
  const Rect area{{0, 0}, {town.size_m, town.size_m}};
  std::set<std::string> names;
  // Overlaps by a sweep along x: each building meets only those starting before it ends.
  std::vector<size_t> by_x(town.buildings.size());
  for (size_t i = 0; i < by_x.size(); ++i) by_x[i] = i;
  std::sort(by_x.begin(), by_x.end(), [&](size_t a, size_t b) {
    return town.buildings[a].footprint.min.x < town.buildings[b].footprint.min.x;
  });
  for (size_t k = 0; k < by_x.size(); ++k) {
    const Rect& r = town.buildings[by_x[k]].footprint;
    for (size_t m = k + 1; m < by_x.size() && town.buildings[by_x[m]].footprint.min.x < r.max.x;
         ++m) {
      const Rect& o = town.buildings[by_x[m]].footprint;
      if (r.min.y < o.max.y && o.min.y < r.max.y)
        return bad("buildings[", std::max(by_x[k], by_x[m]), "].footprint: overlaps buildings[",
                   std::min(by_x[k], by_x[m]), "]");
    }
  }
  for (size_t i = 0; i < town.buildings.size(); ++i) {
    const Building& b = town.buildings[i];
    const std::string at = absl::StrCat("buildings[", i, "]");
    if (b.footprint.min.x >= b.footprint.max.x || b.footprint.min.y >= b.footprint.max.y)
      return bad(at, ".footprint: empty");
    if (!area.Contains(b.footprint.min) || !area.Contains(b.footprint.max))
      return bad(at, ".footprint: outside the town");
    if (!(b.height_m > 0 && b.height_m <= 500)) return bad(at, ".height_m: expected (0, 500]");
    if (b.facade < 0 || b.facade > 3) return bad(at, ".facade: expected 0..3");
    if (!area.Contains(b.entrance)) return bad(at, ".entrance: outside the town");
    if (b.place < -1 || b.place >= static_cast<int>(town.places.size()))
      return bad(at, ".place: no such place index");
  }
  // Entrances outside every footprint, looked up in the building grid.
  const BuildingGrid grid(town.buildings, town.size_m, 8.0);
  for (size_t i = 0; i < town.buildings.size(); ++i) {
    std::optional<int> inside;
    grid.ForEachNear(town.buildings[i].entrance, 0, [&](int j) {
      if (town.buildings[j].footprint.Contains(town.buildings[i].entrance)) inside = j;
    });
    if (inside) return bad("buildings[", i, "].entrance: inside buildings[", *inside, "]");
  }
  for (size_t i = 0; i < town.places.size(); ++i) {
    const Place& p = town.places[i];
    const std::string at = absl::StrCat("places[", i, "]");
    if (p.name.empty() || !names.insert(p.name).second) return bad(at, ".name: empty or repeated");
    if (p.building < 0 || p.building >= static_cast<int>(town.buildings.size()) ||
        town.buildings[p.building].place != static_cast<int>(i))
      return bad(at, ".building: must be a building whose place is this one");
    for (size_t k = 0; k < p.items.size(); ++k)
      if (p.items[k].name.empty() || !(p.items[k].price >= 0) || p.items[k].stock < 0)
        return bad(at, ".items[", k, "]: needs a name, price >= 0 and stock >= 0");
  }
  for (size_t i = 0; i < town.characters.size(); ++i) {
    const Character& c = town.characters[i];
    const std::string at = absl::StrCat("characters[", i, "]");
    if (c.name.empty() || !names.insert(c.name).second) return bad(at, ".name: empty or repeated");
    const int home = town.FindPlace(c.residence);
    if (home < 0 || town.places[home].type != PlaceType::kAccommodation)
      return bad(at, ".residence: must name an accommodation place");
    if (!(c.cash >= 0)) return bad(at, ".cash: must be >= 0");
    if (!c.group.empty() && town.FindGroup(c.group) < 0) return bad(at, ".group: no such group");
    for (const std::string& place : c.known_places)
      if (town.FindPlace(place) < 0) return bad(at, ".known_places: no place ", place);
  }
  for (size_t i = 0; i < town.groups.size(); ++i) {
    const Group& g = town.groups[i];
    const std::string at = absl::StrCat("groups[", i, "]");
    if (g.name.empty() || !names.insert(g.name).second) return bad(at, ".name: empty or repeated");
    if (!g.meeting_place.empty() && town.FindPlace(g.meeting_place) < 0)
      return bad(at, ".meeting_place: no such place");
    for (const std::string& m : g.members)
      if (town.FindCharacter(m) < 0) return bad(at, ".members: no character ", m);
  }
  for (size_t i = 0; i < town.streets.size(); ++i)
    if (!(town.streets[i].width_m > 0)) return bad("streets[", i, "].width_m: must be > 0");
  return absl::OkStatus();
}

std::string TownToJson(const Town& town) {
  json j;
  j["name"] = town.name;
  j["size_m"] = town.size_m;
  j["start_time"] = town.start_time;
  for (const Street& s : town.streets)
    j["streets"].push_back(
        {{"name", s.name}, {"from", ToJson(s.from)}, {"to", ToJson(s.to)}, {"width_m", s.width_m}});
  for (const Building& b : town.buildings)
    j["buildings"].push_back({{"name", b.name},
                              {"min", ToJson(b.footprint.min)},
                              {"max", ToJson(b.footprint.max)},
                              {"height_m", b.height_m},
                              {"facade", b.facade},
                              {"colour", ToJson(b.colour)},
                              {"entrance", ToJson(b.entrance)},
                              {"place", b.place}});
  for (const Place& p : town.places) {
    json place = {{"name", p.name},
                  {"type", PlaceTypeName(p.type)},
                  {"building", p.building},
                  {"description", p.description}};
    for (const StoreItem& item : p.items)
      place["items"].push_back({{"name", item.name}, {"price", item.price}, {"stock", item.stock}});
    j["places"].push_back(place);
  }
  for (const Group& g : town.groups)
    j["groups"].push_back({{"name", g.name},
                           {"description", g.description},
                           {"meeting_place", g.meeting_place},
                           {"members", g.members}});
  for (const Character& c : town.characters)
    j["characters"].push_back({{"name", c.name},
                               {"age", c.age},
                               {"occupation", c.occupation},
                               {"values", c.values},
                               {"hobbies", c.hobbies},
                               {"lifestyle", c.lifestyle},
                               {"community_goal", c.community_goal},
                               {"cash", c.cash},
                               {"residence", c.residence},
                               {"known_places", c.known_places},
                               {"familiar_agents", c.familiar_agents},
                               {"group", c.group},
                               {"shirt", ToJson(c.shirt)},
                               {"trousers", ToJson(c.trousers)},
                               {"appearance", c.appearance}});
  return j.dump(1);
}

absl::StatusOr<Town> TownFromJson(const std::string& text) {
  json root = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded()) return absl::InvalidArgumentError("town: not valid JSON");
  Town town;
  try {
    const Reader r(root, "");
    town.name = r.String("name");
    town.size_m = r.Number("size_m");
    town.start_time = r.String("start_time", town.start_time);
    r.Each("streets", [&](const Reader& s) {
      town.streets.push_back(
          {s.String("name"), s.Point("from"), s.Point("to"), s.Number("width_m", 10.0)});
    });
    r.Each("buildings", [&](const Reader& b) {
      Building building;
      building.name = b.String("name");
      building.footprint = {b.Point("min"), b.Point("max")};
      building.height_m = b.Number("height_m");
      building.facade = b.Integer("facade", 0);
      building.colour = b.Colour("colour", building.colour);
      building.entrance = b.Point("entrance");
      building.place = b.Integer("place", -1);
      town.buildings.push_back(building);
    });
    r.Each("places", [&](const Reader& p) {
      Place place;
      place.name = p.String("name");
      const auto type = ParsePlaceType(p.String("type"));
      if (!type) throw Reader::Error{p.Path("type") + ": not one of the six place types"};
      place.type = *type;
      place.building = p.Integer("building");
      place.description = p.String("description");
      p.Each("items", [&](const Reader& item) {
        place.items.push_back(
            {item.String("name"), item.Number("price"), item.Integer("stock", 1)});
      });
      town.places.push_back(place);
    });
    r.Each("groups", [&](const Reader& g) {
      town.groups.push_back({g.String("name"), g.String("description"), g.String("meeting_place"),
                             g.Strings("members")});
    });
    r.Each("characters", [&](const Reader& c) {
      Character ch;
      ch.name = c.String("name");
      ch.age = c.Integer("age", 30);
      ch.occupation = c.String("occupation");
      ch.values = c.String("values");
      ch.hobbies = c.String("hobbies");
      ch.lifestyle = c.String("lifestyle");
      ch.community_goal = c.String("community_goal");
      ch.cash = c.Number("cash", 100.0);
      ch.residence = c.String("residence");
      ch.known_places = c.Strings("known_places");
      ch.familiar_agents = c.Strings("familiar_agents");
      ch.group = c.String("group");
      ch.shirt = c.Colour("shirt", ch.shirt);
      ch.trousers = c.Colour("trousers", ch.trousers);
      ch.appearance = c.String("appearance");
      town.characters.push_back(ch);
    });
  } catch (const Reader::Error& e) {
    return absl::InvalidArgumentError("town: " + e.message);
  }
  if (absl::Status s = ValidateTown(town); !s.ok())
    return absl::InvalidArgumentError(absl::StrCat("town: ", s.message()));
  return town;
}

absl::StatusOr<Town> LoadTown(const std::string& path) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  absl::StatusOr<Town> town = TownFromJson(text);
  if (!town.ok())
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", town.status().message()));
  return town;
}

absl::Status SaveTown(const Town& town, const std::string& path) {
  std::ofstream out(path);
  out << TownToJson(town) << "\n";
  out.close();
  if (!out) return absl::UnavailableError("cannot write " + path);
  return absl::OkStatus();
}

}  // namespace ella::sim
