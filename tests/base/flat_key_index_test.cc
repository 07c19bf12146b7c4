#include "ella/base/flat_key_index.h"

#include <gtest/gtest.h>

#include <random>
#include <unordered_map>

namespace ella {
namespace {

TEST(FlatKeyIndexTest, NumbersKeysInFirstInsertionOrder) {
  FlatKeyIndex index;
  EXPECT_EQ(index.Insert(42), std::make_pair(0u, true));
  EXPECT_EQ(index.Insert(0), std::make_pair(1u, true));  // 0 is a key like any other
  EXPECT_EQ(index.Insert(UINT64_MAX), std::make_pair(2u, true));
  EXPECT_EQ(index.Insert(42), std::make_pair(0u, false));
  EXPECT_EQ(index.size(), 3u);
  EXPECT_TRUE(index.Contains(0));
  EXPECT_FALSE(index.Contains(7));
  EXPECT_EQ(index.keys(), (std::vector<uint64_t>{42, 0, UINT64_MAX}));
}

TEST(FlatKeyIndexTest, AgreesWithAHashMapThroughGrowth) {
  // Starts small so that it grows many times; keys collide in their low bits like packed voxels.
  FlatKeyIndex index(4);
  std::unordered_map<uint64_t, uint32_t> reference;
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20000; ++i) {
    const uint64_t key = (rng() % 3000) << 42 | (rng() % 5);
    const auto [number, inserted] = index.Insert(key);
    const auto [it, fresh] = reference.try_emplace(key, static_cast<uint32_t>(reference.size()));
    ASSERT_EQ(inserted, fresh);
    ASSERT_EQ(number, it->second);
  }
  EXPECT_EQ(index.size(), reference.size());
  for (uint64_t probe = 0; probe < 1000; ++probe) {
    const uint64_t key = probe << 42 | (probe % 7);
    EXPECT_EQ(index.Contains(key), reference.contains(key)) << key;
    const auto it = reference.find(key);
    EXPECT_EQ(index.Find(key),
              it == reference.end() ? std::nullopt : std::optional<uint32_t>(it->second))
        << key;
  }
}

TEST(FlatKeyIndexTest, ResetEmptiesIt) {
  FlatKeyIndex index;
  for (uint64_t k = 0; k < 100; ++k) index.Insert(k);
  index.Reset(10);
  EXPECT_EQ(index.size(), 0u);
  EXPECT_FALSE(index.Contains(5));
  EXPECT_EQ(index.Insert(5), std::make_pair(0u, true));
}

}  // namespace
}  // namespace ella
