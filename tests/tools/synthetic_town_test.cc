#include "synthetic_town.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace ella::tools::bench {
namespace {

TEST(SyntheticTownTest, IsDeterministicForASeed) {
  SyntheticTown a(TownConfig{}), b(TownConfig{});
  const auto ea = a.NextEvents(200), eb = b.NextEvents(200);
  for (size_t i = 0; i < ea.size(); ++i)
    EXPECT_EQ(ea[i].SerializeAsString(), eb[i].SerializeAsString());
  TownConfig other;
  other.seed = 2;
  EXPECT_NE(SyntheticTown(other).NextEvents(1)[0].description(), ea[0].description());
}

TEST(SyntheticTownTest, EventsAreTimeOrderedInTownAndClusteredAtPlaces) {
  TownConfig config;
  SyntheticTown town(config);
  const auto events = town.NextEvents(5000);
  std::map<std::string, std::pair<double, double>> first_seen;
  int64_t previous = 0;
  for (const auto& e : events) {
    EXPECT_GT(e.created_at().seconds(), previous);
    previous = e.created_at().seconds();
    // Within the day's 9 hours after 09:00 UTC.
    EXPECT_LT((e.created_at().seconds() - 1746090000) % 86400, 9 * 3600);
    auto [it, inserted] = first_seen.try_emplace(e.place(), e.location().x(), e.location().y());
    const double dx = e.location().x() - it->second.first,
                 dy = e.location().y() - it->second.second;
    EXPECT_LT(std::sqrt(dx * dx + dy * dy), 12 * config.place_spread_m) << e.place();
  }
  EXPECT_GT(first_seen.size(), 10u);
}

TEST(SyntheticTownTest, PaperDimsComeWithUnitVectorsAndSomeMissingImages) {
  TownConfig config;
  config.external_vectors = true;
  SyntheticTown town(config);
  int without_image = 0;
  for (const auto& e : town.NextEvents(300)) {
    ASSERT_EQ(e.text_embedding_size(), 1536);
    double norm = 0;
    for (float v : e.text_embedding()) norm += static_cast<double>(v) * v;
    EXPECT_NEAR(norm, 1.0, 1e-4);
    if (e.image_embedding_size() == 0) {
      ++without_image;
    } else {
      EXPECT_EQ(e.image_embedding_size(), 512);
    }
  }
  EXPECT_GT(without_image, 30);
  EXPECT_LT(without_image, 150);
  const auto query = town.MakeQuery("a", 10);
  EXPECT_EQ(query.text_embedding_size(), 1536);
  EXPECT_TRUE(query.read_only());
}

}  // namespace
}  // namespace ella::tools::bench
