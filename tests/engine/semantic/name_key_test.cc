#include "semantic/name_key.h"

#include <gtest/gtest.h>

#include <set>

namespace ella::engine {
namespace {

TEST(NameKeyTest, SpellingsOfOneNameShareAKey) {
  EXPECT_EQ(NameKey("Old Cafe"), "old cafe");
  EXPECT_EQ(NameKey("  old   CAFE. "), "old cafe");
  EXPECT_EQ(NameKey("Bob's House"), "bob s house");
  EXPECT_EQ(NameKey("Café Noir"), "caf\xc3\xa9 noir");  // UTF-8 bytes kept, ASCII lowered
  EXPECT_EQ(NameKey("?!"), "");
}

TEST(NameKeyTest, FindsLongestMentionsWithoutOverlap) {
  const std::set<std::string> keys = {"bob", "red team", "red", "old cafe", "cafe"};
  const auto is_key = [&](const std::string& k) { return keys.count(k) > 0; };
  const std::vector<NameMention> found =
      FindMentions(NameWords("Does Bob's Red Team meet at the Old Cafe?"), is_key);
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found[0].key, "bob");
  EXPECT_EQ(found[0].first_word, 1u);
  EXPECT_EQ(found[1].key, "red team");
  EXPECT_EQ(found[1].word_count, 2u);
  EXPECT_EQ(found[2].key, "old cafe");
  EXPECT_TRUE(FindMentions(NameWords("nobody here"), is_key).empty());
}

}  // namespace
}  // namespace ella::engine
