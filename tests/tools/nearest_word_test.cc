#include "nearest_word.h"

#include <gtest/gtest.h>

namespace ella::cli {
namespace {

TEST(NearestWordTest, SuggestsNearMissesSwapsAndPrefixesButNotStrangers) {
  const std::vector<std::string> commands = {"generate", "serve", "run", "scenario", "map"};
  EXPECT_EQ(NearestWord("rnu", commands), "run");           // two letters swapped
  EXPECT_EQ(NearestWord("genrate", commands), "generate");  // one missing
  EXPECT_EQ(NearestWord("scen", commands), "scenario");     // a prefix
  EXPECT_EQ(NearestWord("agents creat", {"agents create", "agents list"}), "agents create");
  EXPECT_EQ(NearestWord("frobnicate", commands), std::nullopt);
  EXPECT_EQ(NearestWord("x", {}), std::nullopt);
}

TEST(NearestWordTest, HelpWords) {
  for (const char* word : {"-h", "--help", "-help"}) EXPECT_TRUE(IsHelpWord(word)) << word;
  for (const char* word : {"help", "--h", "-hh", "--helpfull"}) EXPECT_FALSE(IsHelpWord(word));
}

}  // namespace
}  // namespace ella::cli
