#include "episodic/relevance_clusters.h"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "episodic/event_index.h"

namespace ella::engine {
namespace {

constexpr uint32_t kDim = 64;
constexpr int kTopics = 12;

/// Unit vectors around kTopics random directions, the topic of each row kept.
class ClusteredVectors {
 public:
  explicit ClusteredVectors(uint32_t seed) : rng_(seed) {
    std::normal_distribution<float> gauss(0.0f, 1.0f);
    for (int t = 0; t < kTopics; ++t) {
      std::vector<float> c(kDim);
      for (float& x : c) x = gauss(rng_);
      centres_.push_back(c);
    }
  }
  std::vector<float> Around(int topic, float noise) {
    std::normal_distribution<float> gauss(0.0f, noise);
    std::vector<float> v = centres_[topic];
    for (float& x : v) x += gauss(rng_);
    return v;
  }
  std::mt19937& rng() { return rng_; }

 private:
  std::mt19937 rng_;
  std::vector<std::vector<float>> centres_;
};

struct EncodedRows {
  std::vector<int8_t> codes;
  std::vector<CodeParams> params;
  std::vector<int> topic;
};

EncodedRows Encode(const CodeLayout& layout, ClusteredVectors& vectors, size_t rows) {
  EncodedRows out;
  out.codes.resize(rows * layout.code_bytes());
  for (size_t r = 0; r < rows; ++r) {
    const int topic = static_cast<int>(r % kTopics);
    out.params.push_back(
        EncodeVector(layout, vectors.Around(topic, 0.3f), &out.codes[r * layout.code_bytes()]));
    out.topic.push_back(topic);
  }
  return out;
}

RelevanceClusters::Config SmallConfig() {
  RelevanceClusters::Config config;
  config.clusters_per_generation = 24;
  config.min_rows = 512;
  config.sample_per_cluster = 16;
  return config;
}

TEST(RelevanceClustersTest, TrainsOnlyOnceRowsHaveGrownEnough) {
  RelevanceClusters clusters(CodeLayout(kDim), SmallConfig());
  EXPECT_FALSE(clusters.TrainingDue(511));
  EXPECT_TRUE(clusters.TrainingDue(512));
  ClusteredVectors vectors(1);
  const CodeLayout layout(kDim);
  EncodedRows rows = Encode(layout, vectors, 512);
  EXPECT_EQ(clusters.Nearest(rows.codes.data()), RelevanceClusters::kNone);
  std::vector<RelevanceClusters::SampleRow> sample;
  for (size_t r = 0; r < 512; ++r) sample.push_back({&rows.codes[r * kDim], &rows.params[r]});
  clusters.Train(sample, 512);
  EXPECT_EQ(clusters.generations(), 1u);
  EXPECT_FALSE(clusters.TrainingDue(512 * 4 - 1));
  EXPECT_TRUE(clusters.TrainingDue(512 * 4));
  EXPECT_NE(clusters.Nearest(rows.codes.data()), RelevanceClusters::kNone);
}

TEST(RelevanceClustersTest, ClustersFollowTheTopicsAndProbesFindTheQueryTopic) {
  const CodeLayout layout(kDim);
  ClusteredVectors vectors(7);
  EncodedRows rows = Encode(layout, vectors, 3000);
  RelevanceClusters clusters(layout, SmallConfig());
  std::vector<RelevanceClusters::SampleRow> sample;
  for (size_t r = 0; r < rows.params.size(); r += 7) {  // 7: every topic is sampled
    sample.push_back({&rows.codes[r * kDim], &rows.params[r]});
  }
  clusters.Train(sample, rows.params.size());
  std::map<uint32_t, std::map<int, int>> topics_of_cluster;
  for (size_t r = 0; r < rows.params.size(); ++r) {
    const uint32_t c = clusters.Nearest(&rows.codes[r * kDim]);
    ASSERT_LT(c, clusters.cluster_count());
    clusters.AddMember(c, static_cast<uint32_t>(r));
    ++topics_of_cluster[c][rows.topic[r]];
  }
  // Purity: the rows of a cluster share a topic.
  int pure = 0;
  for (const auto& [cluster, topics] : topics_of_cluster) {
    int best = 0;
    for (const auto& [topic, count] : topics) best = std::max(best, count);
    pure += best;
  }
  EXPECT_GE(pure, static_cast<int>(0.95 * rows.params.size()));

  // The nearest clusters of a query about a topic hold that topic's rows; the far ones do not.
  for (int topic = 0; topic < kTopics; ++topic) {
    const std::vector<float> q = vectors.Around(topic, 0.3f);
    const CodeQuery query(layout, q);
    const std::vector<uint32_t> near = clusters.Probe(query, 200, 0);
    ASSERT_FALSE(near.empty());
    int same = 0, total = 0;
    for (uint32_t c : near) {
      for (uint32_t r : clusters.members(c)) {
        same += rows.topic[r] == topic;
        ++total;
      }
    }
    EXPECT_GE(total, 200);
    EXPECT_GE(same, 200) << "topic " << topic;
    // With a far budget the probe also reaches clusters of other topics.
    const std::vector<uint32_t> both = clusters.Probe(query, 200, 200);
    EXPECT_GT(both.size(), near.size());
  }
}

TEST(RelevanceClustersTest, EveryRowOfTheIndexBelongsToItsClusterThroughDeletesAndCompaction) {
  EventIndex index(kDim, 0);
  ClusteredVectors vectors(3);
  constexpr uint64_t kEvents = 9000;  // past the first training (4096 rows)
  for (uint64_t id = 1; id <= kEvents; ++id) {
    const std::vector<float> text = vectors.Around(static_cast<int>(id % kTopics), 0.3f);
    index.Append(index.MakeEntry(id, 0, 0, std::nullopt, "", "", {}, text, {}));
  }
  for (uint64_t id = 1; id <= kEvents; id += 2) ASSERT_TRUE(index.Remove(id));
  const auto check = [&](size_t expected_rows) {
    const RelevanceClusters& clusters = index.text_clusters();
    ASSERT_GE(clusters.generations(), 1u);
    std::set<uint32_t> seen;
    for (uint32_t c = 0; c < clusters.cluster_count(); ++c) {
      for (uint32_t g : clusters.members(c)) {
        const EventIndex::Chunk& chunk = index.chunk(g / EventIndex::kChunkEvents);
        ASSERT_EQ(chunk.text_cluster[g % EventIndex::kChunkEvents], c);
        EXPECT_TRUE(seen.insert(g).second) << "slot " << g << " in two clusters";
      }
    }
    EXPECT_EQ(seen.size(), expected_rows);
  };
  check(kEvents);  // tombstones stay members until compaction
  index.MaybeCompact();
  check(kEvents / 2);
}

}  // namespace
}  // namespace ella::engine
