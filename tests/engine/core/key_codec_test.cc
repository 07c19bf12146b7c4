#include "core/key_codec.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace ella::engine::keys {
namespace {

TEST(KeyCodecTest, EventKeysSortInAgentThenIdOrder) {
  // Byte-wise order (RocksDB's default comparator) must equal numeric order.
  const std::vector<std::pair<uint32_t, uint64_t>> ordered = {
      {1, 1}, {1, 255}, {1, 256}, {1, 65536}, {1, (1ull << 40)}, {2, 0}, {256, 1}, {257, 0}};
  for (size_t i = 0; i + 1 < ordered.size(); ++i) {
    EXPECT_LT(EventKey(ordered[i].first, ordered[i].second),
              EventKey(ordered[i + 1].first, ordered[i + 1].second))
        << i;
  }
}

TEST(KeyCodecTest, AgentPrefixRangeContainsExactlyTheAgentsKeys) {
  const std::string begin = AgentPrefix(7);
  const std::string end = AgentPrefixEnd(7);
  for (uint64_t id : {0ull, 1ull, 1ull << 63, ~0ull}) {
    const std::string key = VectorKey(7, id, Modality::kImage);
    EXPECT_GE(key, begin);
    EXPECT_LT(key, end);
  }
  EXPECT_GE(EventKey(8, 0), end);
  EXPECT_LT(EventKey(6, ~0ull), begin);
}

TEST(KeyCodecTest, VectorKeysFollowTheirEventKey) {
  EXPECT_LT(EventKey(3, 10), VectorKey(3, 10, Modality::kText));
  EXPECT_LT(VectorKey(3, 10, Modality::kText), VectorKey(3, 10, Modality::kImage));
  EXPECT_LT(VectorKey(3, 10, Modality::kImage), EventKey(3, 11));
}

TEST(KeyCodecTest, ParseRoundTripsAndRejectsOtherShapes) {
  const auto event = ParseEventKey(EventKey(0x01020304, 0x0A0B0C0D0E0F1011ull));
  ASSERT_TRUE(event.has_value());
  EXPECT_EQ(event->agent, 0x01020304u);
  EXPECT_EQ(event->event, 0x0A0B0C0D0E0F1011ull);
  EXPECT_FALSE(event->modality.has_value());

  const auto vector = ParseEventKey(VectorKey(5, 6, Modality::kImage));
  ASSERT_TRUE(vector.has_value());
  EXPECT_EQ(vector->modality, Modality::kImage);

  EXPECT_FALSE(ParseEventKey("short").has_value());
  std::string bad_modality = EventKey(5, 6);
  bad_modality.push_back('\x07');
  EXPECT_FALSE(ParseEventKey(bad_modality).has_value());
}

TEST(KeyCodecTest, BigEndianRoundTrip) {
  std::string bytes;
  AppendBigEndian64(0x8000000000000001ull, bytes);
  EXPECT_EQ(static_cast<unsigned char>(bytes[0]), 0x80);
  EXPECT_EQ(ReadBigEndian64(bytes), 0x8000000000000001ull);
  bytes.clear();
  AppendBigEndian32(0xDEADBEEF, bytes);
  EXPECT_EQ(ReadBigEndian32(bytes), 0xDEADBEEFu);
}

}  // namespace
}  // namespace ella::engine::keys
