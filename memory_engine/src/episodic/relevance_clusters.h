#pragma once

// The approximate mode's index on the relevance side: an inverted file (IVF) over one modality's
// int8 codes. Spherical k-means centroids partition the vectors; a query reads the members of
// the clusters whose centroids are most similar to it (where the most relevant events are) and
// of those least similar (where the least relevant are: normalisation needs both extremes).
//
// The index grows without rebuilding: rows join the nearest centroid of the newest generation,
// and once the rows have grown by Config::growth since the last training, a new generation of
// centroids is trained on a sample of all rows. Older rows keep their clusters, so a query
// probes every generation. Members are global slot numbers of EventIndex (tombstones included,
// checked by the reader); a compaction renumbers them through ClearMembers and AddMember.
#include <cstdint>
#include <span>
#include <vector>

#include "index/vector_code.h"

namespace ella::engine {

class RelevanceClusters {
 public:
  struct Config {
    uint32_t clusters_per_generation = 256;  ///< k of each k-means training
    uint32_t min_rows = 4096;          ///< rows before the first training (and its sample size)
    uint32_t growth = 4;               ///< train again when the rows reach growth x the last count
    uint32_t sample_per_cluster = 16;  ///< training rows per centroid, at most
    uint32_t iterations = 6;           ///< Lloyd iterations per training
  };

  /// One row of the training sample: its codes and their parameters.
  struct SampleRow {
    const int8_t* codes = nullptr;
    const CodeParams* params = nullptr;
  };

  static constexpr uint32_t kNone = UINT32_MAX;

  explicit RelevanceClusters(const CodeLayout& layout);
  RelevanceClusters(const CodeLayout& layout, const Config& config);

  // ---- Writers (under EventIndex's exclusive lock).
  /// The nearest centroid of the newest generation to a code row; kNone before any training.
  uint32_t Nearest(const int8_t* codes) const;
  void AddMember(uint32_t cluster, uint32_t global_slot);
  /// Keeps the live member counts that probing budgets with.
  void RemoveMember(uint32_t cluster);
  void ClearMembers();
  /// Whether a modality with `rows` rows should train a new generation now.
  bool TrainingDue(uint64_t rows) const;
  /// Trains a generation on `sample` (at least one row); `rows` is the modality's row count.
  void Train(std::span<const SampleRow> sample, uint64_t rows);
  /// How many rows a training samples.
  size_t SampleSize() const;

  // ---- Readers (under the shared lock).
  /// Clusters to read for a unit query: the most similar ones until they hold `near_members`
  /// live members (and the best of every generation), then the least similar ones until they
  /// hold `far_members`.
  std::vector<uint32_t> Probe(const CodeQuery& query, size_t near_members,
                              size_t far_members) const;
  const std::vector<uint32_t>& members(uint32_t cluster) const { return members_[cluster]; }
  size_t cluster_count() const { return members_.size(); }
  size_t generations() const { return generation_begin_.size(); }

 private:
  /// Integer dot products of `codes` with the quantised centroids [begin, end).
  void CentroidDots(const int8_t* codes, uint32_t begin, uint32_t end, int32_t* out) const;

  CodeLayout layout_;
  Config config_;
  std::vector<int8_t> centroid_codes_;      ///< clusters x padded_dim, unit centroids quantised
  std::vector<float> centroid_steps_;       ///< per cluster: centroid ~ step * codes
  std::vector<uint32_t> generation_begin_;  ///< first cluster of each generation
  std::vector<uint32_t> all_rows_;          ///< 0, 1, 2, ...: the kernel's row list
  std::vector<std::vector<uint32_t>> members_;
  std::vector<uint32_t> live_;  ///< live members per cluster
  uint64_t trained_rows_ = 0;   ///< rows at the last training
};

}  // namespace ella::engine
