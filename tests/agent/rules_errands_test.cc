// The Leadership Quest's errands as the rules backbone reads them.
#include "backbones/rules_errands.h"

#include <gtest/gtest.h>

#include "backbones/rules_phrases.h"

namespace ella::agent {
namespace {

std::vector<KnownFact> Known(const std::vector<ExtractedFact>& facts) {
  std::vector<KnownFact> out;
  for (const ExtractedFact& f : facts)
    out.push_back({f.subject, f.predicate, f.object, f.value, f.text});
  return out;
}

TEST(RulesErrandsTest, ALeaderHandsOneErrandToEachMemberAndKeepsTheRest) {
  std::vector<KnownFact> k = Known(ReadQuestGoal(
      "You lead Club. By 11:00, buy 1 cake, 2 tea from the town's stores and bring them to "
      "Corner Market. Only you know this list: ask your group's members to help.",
      "Ann"));
  k.push_back({"Bob", "member_of", "Club", "", ""});
  std::vector<Errand> own = ErrandsOf(k, "Ann");
  ASSERT_EQ(own.size(), 2u);
  EXPECT_EQ(own[0].item, "cake");
  EXPECT_EQ(own[0].place, "Corner Market");
  EXPECT_EQ(own[0].due, "11:00");
  EXPECT_EQ(own[1].item, "tea");
  // Carol is not in the group; Bob is.
  EXPECT_FALSE(ErrandFor(k, "Ann", "Carol"));
  std::optional<Errand> for_bob = ErrandFor(k, "Ann", "Bob");
  ASSERT_TRUE(for_bob);
  EXPECT_EQ(ErrandLine(*for_bob), "Please buy cake and bring it to Corner Market by 11:00.");

  // What Bob heard, read back: he buys the cake; Ann is left with the tea and asks no more.
  std::vector<KnownFact> bob = Known(ReadFacts(ErrandLine(*for_bob), "Bob"));
  ASSERT_EQ(ErrandsOf(bob, "Bob").size(), 1u);
  EXPECT_EQ(ErrandsOf(bob, "Bob")[0].item, "cake");
  k.push_back({"Bob", "buys", "", "cake", ""});
  ASSERT_EQ(ErrandsOf(k, "Ann").size(), 1u);
  EXPECT_EQ(ErrandsOf(k, "Ann")[0].item, "tea");
  EXPECT_FALSE(ErrandFor(k, "Ann", "Bob"));
}

TEST(RulesErrandsTest, AStoreThatLackedTheItemIsNotTriedAgain) {
  std::vector<KnownFact> k = {{"Corner Market", "place_type", "", "stores", ""},
                              {"Elm House", "place_type", "", "accommodation", ""},
                              {"Old Shop", "place_type", "", "stores", ""}};
  EXPECT_EQ(StoreFor(k, "tea"), "Corner Market");
  for (const ExtractedFact& f :
       ReadActionEvent(NotBoughtEvent("tea", "Corner Market", "tea is sold out here"), "Ann")) {
    k.push_back({f.subject, f.predicate, f.object, f.value, f.text});
  }
  EXPECT_EQ(StoreFor(k, "tea"), "Old Shop");
  EXPECT_EQ(StoreFor(k, "cake"), "Corner Market");
  const std::vector<ExtractedFact> bought = ReadActionEvent(BoughtEvent("tea", "Old Shop"), "Ann");
  ASSERT_EQ(bought.size(), 1u);
  EXPECT_EQ(bought[0].predicate, "bought");
  EXPECT_EQ(bought[0].value, "tea");
}

}  // namespace
}  // namespace ella::agent
