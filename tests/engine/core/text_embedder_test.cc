#include "ella/engine/core/text_embedder.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ella/engine/episodic/retrieval.h"

namespace ella::engine {
namespace {

double Norm(const std::vector<float>& v) {
  double sum = 0;
  for (float x : v) sum += static_cast<double>(x) * x;
  return std::sqrt(sum);
}

TEST(HashedTextEmbedderTest, IsDeterministicAndUnitLength) {
  const HashedTextEmbedder a(kDefaultTextDim), b(kDefaultTextDim);
  const std::vector<float> first = a.Embed("Bob is throwing a party at the park on Saturday");
  const std::vector<float> second = b.Embed("Bob is throwing a party at the park on Saturday");
  ASSERT_EQ(first.size(), kDefaultTextDim);
  EXPECT_EQ(first, second);
  EXPECT_NEAR(Norm(first), 1.0, 1e-5);
}

TEST(HashedTextEmbedderTest, RespectsTheDimension) {
  EXPECT_EQ(HashedTextEmbedder(16).Embed("hello").size(), 16u);
  EXPECT_EQ(HashedTextEmbedder(1536).Embed("hello").size(), 1536u);
}

TEST(HashedTextEmbedderTest, TextWithoutWordsHasNoEmbedding) {
  const HashedTextEmbedder embedder(64);
  EXPECT_TRUE(embedder.Embed("").empty());
  EXPECT_TRUE(embedder.Embed("  ,;!?  ").empty());
}

TEST(HashedTextEmbedderTest, IgnoresCaseAndPunctuation) {
  const HashedTextEmbedder embedder(kDefaultTextDim);
  EXPECT_EQ(embedder.Embed("Party at the PARK!"), embedder.Embed("party at the park"));
}

TEST(HashedTextEmbedderTest, SimilarTextsAreCloserThanUnrelatedOnes) {
  const HashedTextEmbedder embedder(kDefaultTextDim);
  const auto query = embedder.Embed("where is the party on Saturday");
  const auto related = embedder.Embed("Bob said the party is at the park on Saturday");
  const auto inflected = embedder.Embed("parties on saturdays");
  const auto unrelated = embedder.Embed("bought three apples and a loaf of bread");
  EXPECT_GT(CosineSimilarity(query, related), CosineSimilarity(query, unrelated) + 0.2);
  EXPECT_GT(CosineSimilarity(query, inflected), CosineSimilarity(query, unrelated));
}

TEST(HashedTextEmbedderTest, KeepsNonAsciiWordsWhole) {
  const HashedTextEmbedder embedder(kDefaultTextDim);
  const auto cafe = embedder.Embed("café Lumière");
  EXPECT_FALSE(cafe.empty());
  EXPECT_GT(CosineSimilarity(cafe, embedder.Embed("Lumière")), 0.3);
}

}  // namespace
}  // namespace ella::engine
