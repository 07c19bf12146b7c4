#include "seed.h"

#include <cstdio>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "nlohmann/json.hpp"

namespace ella::agent {
namespace {

using json = nlohmann::json;

KnownFact Fact(std::string subject, std::string predicate, std::string object, std::string value,
               std::string text) {
  return {std::move(subject), std::move(predicate), std::move(object), std::move(value),
          std::move(text)};
}

/// The town's places and groups by name, with what the seed needs of them.
struct TownIndex {
  struct PlaceInfo {
    std::string type, building, description;
    double x = 0, y = 0;
  };
  std::map<std::string, PlaceInfo> places;
  std::map<std::string, json> groups;
};

absl::StatusOr<TownIndex> IndexTown(const std::string& town_json) {
  TownIndex index;
  try {
    const json town = json::parse(town_json);
    const json& buildings = town.at("buildings");
    for (const json& p : town.at("places")) {
      TownIndex::PlaceInfo info;
      info.type = p.value("type", "");
      info.description = p.value("description", "");
      const int b = p.at("building").get<int>();
      if (b >= 0 && b < static_cast<int>(buildings.size())) {
        info.building = buildings[b].value("name", "");
        const json& entrance = buildings[b].at("entrance");
        info.x = entrance.at(0).get<double>();
        info.y = entrance.at(1).get<double>();
      }
      index.places[p.at("name").get<std::string>()] = info;
    }
    for (const json& g : town.value("groups", json::array()))
      index.groups[g.at("name").get<std::string>()] = g;
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("town_json: ", e.what()));
  }
  return index;
}

}  // namespace

std::string LocationValue(double x, double y) { return absl::StrFormat("%.1f, %.1f", x, y); }

bool ParseLocationValue(const std::string& value, double* x, double* y) {
  std::vector<absl::string_view> parts = absl::StrSplit(value, ',');
  return parts.size() == 2 && absl::SimpleAtod(absl::StripAsciiWhitespace(parts[0]), x) &&
         absl::SimpleAtod(absl::StripAsciiWhitespace(parts[1]), y);
}

Character CharacterOf(const sim::v1::Character& c) {
  Character out;
  out.name = c.name();
  out.description =
      absl::StrCat(c.age(), " years old, ", c.occupation(), "; values ", c.values(), "; enjoys ",
                   c.hobbies(), "; ", c.lifestyle(), ". Wears ", c.appearance(), ".");
  out.home = c.residence();
  if (!c.group().empty()) out.groups.push_back(c.group());
  out.community_goal = c.community_goal();
  return out;
}

absl::StatusOr<Seed> SeedOf(const sim::v1::Character& c, const std::string& town_json) {
  absl::StatusOr<TownIndex> town = IndexTown(town_json);
  if (!town.ok()) return town.status();
  Seed seed;
  seed.character = CharacterOf(c);
  const std::string& self = c.name();
  json doc = {{"name", self},
              {"description", seed.character.description},
              {"known_places", json::array()},
              {"familiar_agents", json::array()},
              {"groups", json::array()},
              {"knowledge", json::array()}};
  if (!c.residence().empty()) {
    doc["living_place"] = c.residence();
    seed.facts.push_back(Fact(self, "lives_at", c.residence(), "",
                              absl::StrCat(self, " lives at ", c.residence(), ".")));
  }
  std::vector<std::string> places(c.known_places().begin(), c.known_places().end());
  if (!c.residence().empty() &&
      std::find(places.begin(), places.end(), c.residence()) == places.end()) {
    places.push_back(c.residence());
  }
  for (const std::string& name : places) {
    auto it = town->places.find(name);
    if (it == town->places.end()) continue;  // a place the town no longer has
    const TownIndex::PlaceInfo& p = it->second;
    json place = {{"name", name},
                  {"type", p.type},
                  {"location", {p.x, p.y, 0.0}},
                  {"description", p.description}};
    if (!p.building.empty()) place["building"] = p.building;
    doc["known_places"].push_back(place);
    const std::string location = LocationValue(p.x, p.y);
    const std::string text = absl::StrCat(name, "'s entrance is at (", location, ").");
    doc["knowledge"].push_back(
        {{"subject", name}, {"predicate", kLocatedAt}, {"value", location}, {"text", text}});
    seed.facts.push_back(Fact(name, kLocatedAt, "", location, text));
    seed.facts.push_back(Fact(name, "place_type", "", p.type,
                              absl::StrCat(name, " is a place of type ", p.type, ".")));
    seed.places.push_back({name, p.x, p.y});
  }
  for (const std::string& other : c.familiar_agents()) {
    doc["familiar_agents"].push_back({{"name", other}});
    seed.facts.push_back(Fact(self, "knows", other, "", absl::StrCat(self, " knows ", other, ".")));
  }
  if (!c.group().empty()) {
    json group = {{"name", c.group()}, {"members", json::array({self})}};
    auto it = town->groups.find(c.group());
    if (it != town->groups.end()) {
      group["description"] = it->second.value("description", "");
      const std::string place = it->second.value("meeting_place", "");
      if (!place.empty()) {
        group["place"] = place;
        seed.facts.push_back(Fact(c.group(), "meets_at", place, "",
                                  absl::StrCat(c.group(), " meets at ", place, ".")));
      }
      for (const json& m : it->second.value("members", json::array())) {
        const std::string member = m.get<std::string>();
        if (member == self) continue;
        group["members"].push_back(member);
        seed.facts.push_back(Fact(member, "member_of", c.group(), "",
                                  absl::StrCat(member, " is a member of ", c.group(), ".")));
      }
    }
    doc["groups"].push_back(group);
    seed.facts.push_back(Fact(self, "member_of", c.group(), "",
                              absl::StrCat(self, " is a member of ", c.group(), ".")));
  }
  seed.document = doc.dump();
  return seed;
}

}  // namespace ella::agent
