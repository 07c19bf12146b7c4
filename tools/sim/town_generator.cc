#include "town_generator.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "ella/base/status_macros.h"
#include "rng.h"
#include "town_names.h"

namespace ella::sim {
namespace {

// How a preset lays out streets and lots.
struct Layout {
  double spacing_min, spacing_max;  ///< between parallel street centrelines
  double width_min, width_max;      ///< street width
  double setback;                   ///< sidewalk between street edge and building
  double lot_gap;                   ///< between neighbouring buildings
  double height_min, height_max;
  double fill;          ///< chance a lot is built on
  double drop_segment;  ///< chance an inner street segment is missing
  int lots_long;        ///< most lots along a block's long side
  double jitter;        ///< of lot boundaries, as a fraction of a lot
};

Layout LayoutOf(TownPreset preset) {
  switch (preset) {
    case TownPreset::kOldTown:
      return {30, 75, 6, 9, 2, 1.5, 6, 16, 0.95, 0.2, 4, 0.3};
    case TownPreset::kSprawl:
      return {110, 150, 14, 14, 8, 12, 4, 10, 0.55, 0, 2, 0.1};
    case TownPreset::kDenseGrid:
    default:
      return {55, 60, 10, 10, 3, 1.5, 18, 70, 1.0, 0, 3, 0};
  }
}

Rgb Hsv(double hue, double sat, double val) {
  const double c = val * sat, h = std::fmod(hue, 1.0) * 6,
               x = c * (1 - std::fabs(std::fmod(h, 2) - 1));
  double r = 0, g = 0, b = 0;
  if (h < 1)
    r = c, g = x;
  else if (h < 2)
    r = x, g = c;
  else if (h < 3)
    g = c, b = x;
  else if (h < 4)
    g = x, b = c;
  else if (h < 5)
    r = x, b = c;
  else
    r = c, b = x;
  const double m = val - c;
  auto byte = [&](double v) { return static_cast<uint8_t>(std::lround((v + m) * 255)); };
  return {byte(r), byte(g), byte(b)};
}

// Street centrelines along one axis: a first one near the edge, then random spacings.
std::vector<std::pair<double, double>> StreetLines(Rng& rng, const Layout& layout, double size) {
  std::vector<std::pair<double, double>> lines;  // position, width
  double at = layout.width_max / 2 + 4;
  while (at < size - layout.width_max / 2 - 4) {
    lines.push_back({at, rng.Uniform(layout.width_min, layout.width_max)});
    at += rng.Uniform(layout.spacing_min, layout.spacing_max);
  }
  return lines;
}

struct Segment {
  Vec2 from, to;
  double width;
};

class Generator {
 public:
  explicit Generator(const GeneratorConfig& config)
      : config_(config), layout_(LayoutOf(config.preset)), rng_(config.seed * 7919 + 17) {}

  absl::StatusOr<Town> Run() {
    town_.name = absl::StrCat(TownPresetName(config_.preset), "-", config_.seed);
    town_.size_m = config_.size_m;
    town_.start_time = config_.start_time;
    LayStreets();
    LayBuildings();
    RETURN_IF_ERROR(AssignPlaces());
    MakeGroupsAndCharacters();
    if (absl::Status s = ValidateTown(town_); !s.ok())
      return absl::InternalError(absl::StrCat("generated town is invalid: ", s.message()));
    return std::move(town_);
  }

 private:
  void LayStreets() {
    xs_ = StreetLines(rng_, layout_, config_.size_m);
    ys_ = StreetLines(rng_, layout_, config_.size_m);
    std::vector<std::string> street_names = names::StreetNames();
    rng_.Shuffle(street_names);
    size_t next_name = 0;
    auto lay = [&](bool vertical, size_t line, const std::vector<std::pair<double, double>>& across,
                   double at, double width) {
      const std::string name = absl::StrCat(street_names[next_name++ % street_names.size()],
                                            vertical ? " Avenue" : " Street");
      // Inner segments between crossings may be missing (old town); edge streets never are.
      const bool edge = line == 0 || line + 1 == (vertical ? xs_.size() : ys_.size());
      const size_t n = across.size();
      std::vector<bool> keep(n > 0 ? n - 1 : 0, true);
      for (size_t k = 1; k + 2 < n; ++k) keep[k] = edge || rng_.Uniform() >= layout_.drop_segment;
      auto point = [&](size_t k) {
        return vertical ? Vec2{at, across[k].first} : Vec2{across[k].first, at};
      };
      for (size_t k = 0; k < keep.size();) {
        if (!keep[k]) {
          ++k;
          continue;
        }
        size_t end = k;
        while (end < keep.size() && keep[end]) ++end;
        town_.streets.push_back({name, point(k), point(end), width});
        segments_.push_back({point(k), point(end), width});
        k = end;
      }
    };
    for (size_t i = 0; i < xs_.size(); ++i) lay(true, i, ys_, xs_[i].first, xs_[i].second);
    for (size_t i = 0; i < ys_.size(); ++i) lay(false, i, xs_, ys_[i].first, ys_[i].second);
  }

  // Entrance in front of the side facing the nearest street; none if no side faces one.
  std::optional<Vec2> EntranceOf(const Rect& r) const {
    const Vec2 c = r.Centre();
    const Vec2 sides[4][2] = {{{r.min.x, c.y}, {-1, 0}},
                              {{r.max.x, c.y}, {1, 0}},
                              {{c.x, r.min.y}, {0, -1}},
                              {{c.x, r.max.y}, {0, 1}}};
    std::optional<Vec2> best;
    double best_distance = layout_.setback + layout_.width_max / 2 + layout_.lot_gap + 1;
    for (const auto& side : sides) {
      const Vec2 door = side[0] + side[1] * 1.0;
      for (const Segment& s : segments_) {
        const double d = SegmentDistance(door, s.from, s.to);
        if (d < best_distance) {
          best_distance = d;
          best = door;
        }
      }
    }
    return best;
  }

  void LayBuildings() {
    for (size_t i = 0; i + 1 < xs_.size(); ++i)
      for (size_t j = 0; j + 1 < ys_.size(); ++j) {
        const Rect block{{xs_[i].first + xs_[i].second / 2 + layout_.setback,
                          ys_[j].first + ys_[j].second / 2 + layout_.setback},
                         {xs_[i + 1].first - xs_[i + 1].second / 2 - layout_.setback,
                          ys_[j + 1].first - ys_[j + 1].second / 2 - layout_.setback}};
        const double w = block.max.x - block.min.x, h = block.max.y - block.min.y;
        if (w < 8 || h < 8) continue;
        // At most two lots across the short side, so every lot touches the block's edge.
        const bool wide = w >= h;
        const int along =
            std::clamp(static_cast<int>(std::lround((wide ? w : h) / 25)), 1, layout_.lots_long);
        const int across = (wide ? h : w) >= 24 ? 2 : 1;
        const int nx = wide ? along : across, ny = wide ? across : along;
        const std::vector<double> cx = Cuts(block.min.x, block.max.x, nx);
        const std::vector<double> cy = Cuts(block.min.y, block.max.y, ny);
        for (int a = 0; a < nx; ++a)
          for (int b = 0; b < ny; ++b) {
            if (rng_.Uniform() >= layout_.fill) continue;
            const double g = layout_.lot_gap / 2;
            const Rect lot{{cx[a] + (a > 0 ? g : 0), cy[b] + (b > 0 ? g : 0)},
                           {cx[a + 1] - (a + 1 < nx ? g : 0), cy[b + 1] - (b + 1 < ny ? g : 0)}};
            if (lot.max.x - lot.min.x < 5 || lot.max.y - lot.min.y < 5) continue;
            // Sprawl keeps big back yards: the house takes the street end of its lot.
            Rect footprint = lot;
            if (config_.preset == TownPreset::kSprawl) {
              const Vec2 c = lot.Centre();
              const double hw = std::min(14.0, (lot.max.x - lot.min.x) / 2);
              const double hh = std::min(12.0, (lot.max.y - lot.min.y) / 2);
              footprint = {{c.x - hw, c.y - hh}, {c.x + hw, c.y + hh}};
              if (b == 0)
                footprint = {{c.x - hw, lot.min.y}, {c.x + hw, lot.min.y + 2 * hh}};
              else if (b + 1 == ny)
                footprint = {{c.x - hw, lot.max.y - 2 * hh}, {c.x + hw, lot.max.y}};
            }
            const std::optional<Vec2> entrance = EntranceOf(footprint);
            if (!entrance) continue;
            Building building;
            building.name = absl::StrCat("Building ", town_.buildings.size() + 1);
            building.footprint = footprint;
            building.height_m = std::round(rng_.Uniform(layout_.height_min, layout_.height_max));
            building.facade = rng_.Int(0, 3);
            const uint8_t grey = static_cast<uint8_t>(rng_.Int(150, 215));
            building.colour = {grey, static_cast<uint8_t>(grey - rng_.Int(0, 15)),
                               static_cast<uint8_t>(grey - rng_.Int(5, 30))};
            building.entrance = *entrance;
            town_.buildings.push_back(building);
          }
      }
  }

  std::vector<double> Cuts(double lo, double hi, int parts) {
    std::vector<double> cuts{lo};
    const double step = (hi - lo) / parts;
    for (int k = 1; k < parts; ++k)
      cuts.push_back(lo + step * (k + rng_.Uniform(-layout_.jitter, layout_.jitter) / 2));
    cuts.push_back(hi);
    return cuts;
  }

  absl::Status AssignPlaces() {
    // Per type: accommodation houses two characters each; the rest a fixed mix.
    const int counts[kPlaceTypeCount] = {std::max(2, (config_.agents + 1) / 2), 3, 4, 3, 4, 2};
    int total = 0;
    for (int c : counts) total += c;
    if (total > static_cast<int>(town_.buildings.size()))
      return absl::InvalidArgumentError(absl::StrCat(
          "size_m: a ", config_.size_m, " m ", TownPresetName(config_.preset), " town has ",
          town_.buildings.size(), " buildings, fewer than the ", total, " places needed"));
    std::vector<int> order(town_.buildings.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    rng_.Shuffle(order);
    std::vector<std::string> words = names::PlaceWords();
    rng_.Shuffle(words);
    std::set<std::string> used;
    size_t next = 0, word = 0;
    for (int type = 0; type < kPlaceTypeCount; ++type)
      for (int k = 0; k < counts[type]; ++k) {
        Place place;
        do {
          place.name = absl::StrReplaceAll(rng_.Pick(names::PlacePatterns(type)),
                                           {{"{}", words[word++ % words.size()]}});
          if (word > words.size()) place.name += absl::StrCat(" ", word / words.size() + 1);
        } while (!used.insert(place.name).second);
        place.type = static_cast<PlaceType>(type);
        place.building = order[next++];
        const std::string type_name = PlaceTypeName(place.type);
        place.description = absl::StrCat(
            std::string("aeiou").find(type_name[0]) != std::string::npos ? "an " : "a ", type_name,
            " place on ", NearestStreet(town_.buildings[place.building].entrance));
        if (place.type == PlaceType::kStores) {
          std::vector<names::CatalogueItem> catalogue = names::Catalogue();
          rng_.Shuffle(catalogue);
          for (int n = 0, items = rng_.Int(6, 9); n < items; ++n)
            place.items.push_back({catalogue[n].name, catalogue[n].price, rng_.Int(3, 10)});
        }
        Building& b = town_.buildings[place.building];
        b.place = static_cast<int>(town_.places.size());
        b.name = place.name;
        // Public places get their type's hue so they look different from the street.
        b.colour = Hsv(type / 6.0 + 0.03, 0.45, 0.85);
        town_.places.push_back(place);
      }
    return absl::OkStatus();
  }

  std::string NearestStreet(Vec2 p) const {
    double best = INFINITY;
    std::string name;
    for (const Street& s : town_.streets)
      if (const double d = SegmentDistance(p, s.from, s.to); d < best) best = d, name = s.name;
    return name;
  }

  std::vector<int> PlacesOf(PlaceType type) const {
    std::vector<int> out;
    for (size_t i = 0; i < town_.places.size(); ++i)
      if (town_.places[i].type == type) out.push_back(static_cast<int>(i));
    return out;
  }

  void MakeGroupsAndCharacters() {
    std::vector<int> meeting = PlacesOf(PlaceType::kEntertainment);
    for (int i : PlacesOf(PlaceType::kFood)) meeting.push_back(i);
    for (int i : PlacesOf(PlaceType::kOffice)) meeting.push_back(i);
    rng_.Shuffle(meeting);
    std::vector<int> group_order(names::GroupNames().size());
    for (size_t i = 0; i < group_order.size(); ++i) group_order[i] = static_cast<int>(i);
    rng_.Shuffle(group_order);
    const int groups = std::min<int>(config_.groups, static_cast<int>(group_order.size()));
    for (int g = 0; g < groups; ++g) {
      Group group;
      group.name = names::GroupNames()[group_order[g]];
      group.meeting_place = town_.places[meeting[g % meeting.size()]].name;
      group.description = absl::StrCat("A group that meets at ", group.meeting_place, " to ",
                                       names::GroupPurposes()[group_order[g]], ".");
      town_.groups.push_back(group);
    }
    const std::vector<int> homes = PlacesOf(PlaceType::kAccommodation);
    std::set<std::string> used;
    for (int i = 0; i < config_.agents; ++i) {
      Character c;
      do {
        c.name = rng_.Pick(names::FirstNames()) + " " + rng_.Pick(names::LastNames());
      } while (!used.insert(c.name).second);
      c.age = rng_.Int(19, 74);
      c.occupation = rng_.Pick(names::Occupations());
      c.values = rng_.Pick(names::Values());
      c.hobbies = rng_.Pick(names::Hobbies()) + " and " + rng_.Pick(names::Hobbies());
      c.lifestyle = rng_.Pick(names::Lifestyles());
      c.cash = std::round(rng_.Uniform(40, 200));
      c.residence = town_.places[homes[(i / 2) % homes.size()]].name;
      // Distinct appearances: shirt hues spread around the wheel by the golden ratio.
      const double hue = std::fmod(i * 0.6180339887, 1.0);
      c.shirt = Hsv(hue, 0.85, 0.9);
      const int trousers = rng_.Int(0, 2);
      c.trousers = trousers == 0   ? Rgb{30, 40, 90}
                   : trousers == 1 ? Rgb{40, 40, 40}
                                   : Rgb{150, 120, 80};
      c.appearance = absl::StrCat(names::ColourNames()[static_cast<int>(hue * 12) % 12], " shirt, ",
                                  trousers == 0   ? "dark blue"
                                  : trousers == 1 ? "black"
                                                  : "khaki",
                                  " trousers");
      c.known_places.push_back(c.residence);
      if (groups > 0) {
        Group& group = town_.groups[i % groups];
        c.group = group.name;
        group.members.push_back(c.name);
        c.known_places.push_back(group.meeting_place);
        c.community_goal = absl::StrCat("Take part in ", group.name, ", which aims to ",
                                        names::GroupPurposes()[group_order[i % groups]], ".");
      }
      const std::string extra =
          town_.places[rng_.Int(0, static_cast<int>(town_.places.size()) - 1)].name;
      if (std::find(c.known_places.begin(), c.known_places.end(), extra) == c.known_places.end())
        c.known_places.push_back(extra);
      town_.characters.push_back(c);
    }
    // Familiar agents: housemates and fellow group members.
    for (Character& c : town_.characters)
      for (const Character& other : town_.characters)
        if (&other != &c &&
            ((!c.group.empty() && other.group == c.group) || other.residence == c.residence))
          c.familiar_agents.push_back(other.name);
  }

  GeneratorConfig config_;
  Layout layout_;
  Rng rng_;
  Town town_;
  std::vector<std::pair<double, double>> xs_, ys_;
  std::vector<Segment> segments_;
};

}  // namespace

const char* TownPresetName(TownPreset preset) {
  switch (preset) {
    case TownPreset::kOldTown:
      return "old_town";
    case TownPreset::kSprawl:
      return "sprawl";
    case TownPreset::kDenseGrid:
    default:
      return "dense_grid";
  }
}

std::optional<TownPreset> ParseTownPreset(const std::string& name) {
  for (TownPreset p : {TownPreset::kDenseGrid, TownPreset::kOldTown, TownPreset::kSprawl})
    if (name == TownPresetName(p)) return p;
  return std::nullopt;
}

absl::StatusOr<Town> GenerateTown(const GeneratorConfig& config) {
  if (config.agents < 1 || config.agents > 200)
    return absl::InvalidArgumentError("agents: expected 1..200");
  if (config.groups < 0 || config.groups > config.agents)
    return absl::InvalidArgumentError("groups: expected 0..agents");
  if (!(config.size_m >= 100 && config.size_m <= 3000))
    return absl::InvalidArgumentError("size_m: expected 100..3000");
  return Generator(config).Run();
}

}  // namespace ella::sim
