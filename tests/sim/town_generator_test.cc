#include "town_generator.h"

#include <cmath>
#include <set>

#include "gtest/gtest.h"
#include "walk_grid.h"
#include "world.h"

namespace ella::sim {
namespace {

class GeneratorPresetTest : public ::testing::TestWithParam<TownPreset> {};

TEST_P(GeneratorPresetTest, TownsAreValidWalkableAndComplete) {
  GeneratorConfig config;
  config.preset = GetParam();
  config.seed = 7;
  absl::StatusOr<Town> town = GenerateTown(config);
  ASSERT_TRUE(town.ok()) << town.status();
  ASSERT_TRUE(ValidateTown(*town).ok());
  EXPECT_EQ(town->characters.size(), 15u);
  EXPECT_EQ(town->groups.size(), 4u);
  std::set<PlaceType> types;
  for (const Place& p : town->places) {
    types.insert(p.type);
    if (p.type == PlaceType::kStores) {
      EXPECT_GE(p.items.size(), 6u) << p.name;
    }
  }
  EXPECT_EQ(types.size(), 6u);
  for (const Character& c : town->characters) {
    EXPECT_FALSE(c.occupation.empty());
    EXPECT_FALSE(c.values.empty());
    EXPECT_FALSE(c.hobbies.empty());
    EXPECT_FALSE(c.lifestyle.empty());
    EXPECT_FALSE(c.community_goal.empty());
    EXPECT_FALSE(c.familiar_agents.empty());
    EXPECT_FALSE(c.appearance.empty());
    EXPECT_GT(c.cash, 0);
    EXPECT_FALSE(c.group.empty());
  }
  for (const Group& g : town->groups) EXPECT_GE(g.members.size(), 3u);

  // Every entrance on foot from the first character's start, and every entrance on a street:
  // a short free walk straight to the nearest street centreline.
  const WalkGrid grid(*town, WalkGrid::Config{});
  const Vec2 start = StartPosition(*town, 0, nullptr);
  const std::vector<uint8_t> reachable = grid.ReachableFrom(start);
  for (const Building& b : town->buildings) {
    EXPECT_TRUE(grid.Reachable(reachable, b.entrance)) << b.name;
    double best = INFINITY;
    Vec2 street_point;
    for (const Street& s : town->streets) {
      const Vec2 p = NearestOnSegment(b.entrance, s.from, s.to);
      if (const double d = Distance(b.entrance, p); d < best) best = d, street_point = p;
    }
    EXPECT_LT(best, 16) << b.name;
    for (double t = 0; t <= 1; t += 0.02)
      ASSERT_TRUE(grid.Free(b.entrance + (street_point - b.entrance) * t)) << b.name;
  }
  for (size_t i = 0; i < town->characters.size(); ++i)
    EXPECT_TRUE(grid.Reachable(reachable, StartPosition(*town, static_cast<int>(i), nullptr)));
}

INSTANTIATE_TEST_SUITE_P(Presets, GeneratorPresetTest,
                         ::testing::Values(TownPreset::kDenseGrid, TownPreset::kOldTown,
                                           TownPreset::kSprawl),
                         [](const ::testing::TestParamInfo<TownPreset>& preset) {
                           return std::string(TownPresetName(preset.param));
                         });

TEST(GeneratorTest, SameSeedSameTownOtherSeedOtherTown) {
  GeneratorConfig config;
  config.seed = 3;
  const std::string a = TownToJson(*GenerateTown(config)), b = TownToJson(*GenerateTown(config));
  EXPECT_EQ(a, b);
  config.seed = 4;
  EXPECT_NE(a, TownToJson(*GenerateTown(config)));
}

TEST(GeneratorTest, PresetsHaveClearlyDifferentLayouts) {
  auto stats = [](TownPreset preset) {
    GeneratorConfig config;
    config.preset = preset;
    const Town town = *GenerateTown(config);
    double height = 0, area = 0;
    for (const Building& b : town.buildings) {
      height += b.height_m;
      area += (b.footprint.max.x - b.footprint.min.x) * (b.footprint.max.y - b.footprint.min.y);
    }
    return std::tuple(town.buildings.size(), height / town.buildings.size(),
                      area / (600.0 * 600.0));
  };
  const auto [dense_n, dense_h, dense_cover] = stats(TownPreset::kDenseGrid);
  const auto [old_n, old_h, old_cover] = stats(TownPreset::kOldTown);
  const auto [sprawl_n, sprawl_h, sprawl_cover] = stats(TownPreset::kSprawl);
  EXPECT_GT(dense_h, 2 * old_h);  // tall
  EXPECT_GT(old_h, sprawl_h);
  EXPECT_GT(dense_cover, 3 * sprawl_cover);  // packed vs. open ground
  EXPECT_GT(old_n, 4 * sprawl_n);
  EXPECT_GT(dense_n, 4 * sprawl_n);
}

TEST(GeneratorTest, TownFilesRoundTrip) {
  GeneratorConfig config;
  config.preset = TownPreset::kOldTown;
  const Town town = *GenerateTown(config);
  absl::StatusOr<Town> back = TownFromJson(TownToJson(town));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(TownToJson(*back), TownToJson(town));
}

TEST(GeneratorTest, BadConfigsAndBadTownFilesAreRejectedByField) {
  GeneratorConfig config;
  config.agents = 0;
  EXPECT_NE(GenerateTown(config).status().message().find("agents"), std::string::npos);
  config = GeneratorConfig{};
  config.size_m = 120;
  config.preset = TownPreset::kSprawl;
  EXPECT_NE(GenerateTown(config).status().message().find("size_m"), std::string::npos);

  EXPECT_FALSE(TownFromJson("{not json").ok());
  EXPECT_NE(TownFromJson(R"({"name": "x"})").status().message().find("size_m"), std::string::npos);
  Town town = *GenerateTown(GeneratorConfig{});
  town.buildings[1].footprint = town.buildings[0].footprint;
  EXPECT_NE(ValidateTown(town).message().find("overlaps"), std::string::npos);
  town = *GenerateTown(GeneratorConfig{});
  town.characters[0].residence = town.groups[0].meeting_place;
  EXPECT_NE(ValidateTown(town).message().find("characters[0].residence"), std::string::npos);
  std::string text = TownToJson(*GenerateTown(GeneratorConfig{}));
  text.replace(text.find("\"height_m\""), 10, "\"height_x\"");
  EXPECT_NE(TownFromJson(text).status().message().find("buildings[0].height_m: missing"),
            std::string::npos);
}

}  // namespace
}  // namespace ella::sim
