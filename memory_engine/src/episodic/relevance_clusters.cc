#include "episodic/relevance_clusters.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace ella::engine {
namespace {

/// Quantises a unit vector to int8 the way EncodeVector does; returns the step.
float Quantize(std::span<const float> v, int8_t* codes) {
  float max_abs = 0.0f;
  for (float x : v) max_abs = std::max(max_abs, std::abs(x));
  if (max_abs == 0.0f) {
    std::fill(codes, codes + v.size(), int8_t{0});
    return 0.0f;
  }
  const float step = max_abs / 127.0f;
  for (size_t i = 0; i < v.size(); ++i) {
    codes[i] = static_cast<int8_t>(std::clamp(std::nearbyint(v[i] / step), -127.0f, 127.0f));
  }
  return step;
}

}  // namespace

RelevanceClusters::RelevanceClusters(const CodeLayout& layout) : RelevanceClusters(layout, {}) {}

RelevanceClusters::RelevanceClusters(const CodeLayout& layout, const Config& config)
    : layout_(layout), config_(config) {}

void RelevanceClusters::CentroidDots(const int8_t* codes, uint32_t begin, uint32_t end,
                                     int32_t* out) const {
  kernels::Int8DotBatch()(centroid_codes_.data(), layout_.padded_dim, all_rows_.data() + begin,
                          end - begin, codes, layout_.padded_dim, out);
}

uint32_t RelevanceClusters::Nearest(const int8_t* codes) const {
  if (generation_begin_.empty()) return kNone;
  const uint32_t begin = generation_begin_.back();
  const uint32_t end = static_cast<uint32_t>(members_.size());
  std::vector<int32_t> dots(end - begin);
  CentroidDots(codes, begin, end, dots.data());
  uint32_t best = begin;
  float best_score = -INFINITY;
  for (uint32_t c = begin; c < end; ++c) {
    const float score = static_cast<float>(dots[c - begin]) * centroid_steps_[c];
    if (score > best_score) {
      best_score = score;
      best = c;
    }
  }
  return best;
}

void RelevanceClusters::AddMember(uint32_t cluster, uint32_t global_slot) {
  if (cluster == kNone) return;
  members_[cluster].push_back(global_slot);
  ++live_[cluster];
}

void RelevanceClusters::RemoveMember(uint32_t cluster) {
  if (cluster != kNone && live_[cluster] > 0) --live_[cluster];
}

void RelevanceClusters::ClearMembers() {
  for (std::vector<uint32_t>& m : members_) m.clear();
  std::fill(live_.begin(), live_.end(), 0u);
}

bool RelevanceClusters::TrainingDue(uint64_t rows) const {
  if (rows < config_.min_rows) return false;
  return trained_rows_ == 0 || rows >= trained_rows_ * config_.growth;
}

size_t RelevanceClusters::SampleSize() const {
  return size_t{config_.clusters_per_generation} * config_.sample_per_cluster;
}

void RelevanceClusters::Train(std::span<const SampleRow> sample, uint64_t rows) {
  trained_rows_ = rows;
  const uint32_t dim = layout_.padded_dim;
  // Unit vectors of the sample (rows of norm 0 carry no direction).
  std::vector<float> points;
  std::vector<const int8_t*> point_codes;
  for (const SampleRow& row : sample) {
    if (row.params->norm == 0.0) continue;
    const double scale = row.params->step * row.params->inverse_norm;
    for (uint32_t i = 0; i < dim; ++i) points.push_back(static_cast<float>(row.codes[i] * scale));
    point_codes.push_back(row.codes);
  }
  const size_t n = point_codes.size();
  if (n == 0) return;
  const uint32_t k =
      static_cast<uint32_t>(std::clamp<size_t>(n / 16, 1, config_.clusters_per_generation));

  // Spherical k-means, seeded with evenly spaced points (the sample is spread over all rows).
  std::vector<float> centroids(size_t{k} * dim);
  for (uint32_t c = 0; c < k; ++c) {
    const size_t p = c * n / k;
    std::copy_n(points.begin() + static_cast<ptrdiff_t>(p * dim), dim,
                centroids.begin() + size_t{c} * dim);
  }
  std::vector<int8_t> codes(size_t{k} * dim);
  std::vector<float> steps(k);
  std::vector<uint32_t> rows_list(k);
  std::iota(rows_list.begin(), rows_list.end(), 0u);
  std::vector<int32_t> dots(k);
  std::vector<uint32_t> assignment(n);
  for (uint32_t iteration = 0; iteration <= config_.iterations; ++iteration) {
    for (uint32_t c = 0; c < k; ++c) {
      steps[c] = Quantize({&centroids[size_t{c} * dim], dim}, &codes[size_t{c} * dim]);
    }
    if (iteration == config_.iterations) break;  // the final centroids are quantised
    for (size_t p = 0; p < n; ++p) {
      kernels::Int8DotBatch()(codes.data(), dim, rows_list.data(), k, point_codes[p], dim,
                              dots.data());
      uint32_t best = 0;
      float best_score = -INFINITY;
      for (uint32_t c = 0; c < k; ++c) {
        const float score = static_cast<float>(dots[c]) * steps[c];
        if (score > best_score) {
          best_score = score;
          best = c;
        }
      }
      assignment[p] = best;
    }
    std::vector<double> sums(size_t{k} * dim, 0.0);
    std::vector<uint32_t> counts(k, 0);
    for (size_t p = 0; p < n; ++p) {
      double* sum = &sums[size_t{assignment[p]} * dim];
      const float* point = &points[p * dim];
      for (uint32_t i = 0; i < dim; ++i) sum[i] += point[i];
      ++counts[assignment[p]];
    }
    for (uint32_t c = 0; c < k; ++c) {
      if (counts[c] == 0) continue;  // an empty cluster keeps its centroid
      const double* sum = &sums[size_t{c} * dim];
      double norm = 0.0;
      for (uint32_t i = 0; i < dim; ++i) norm += sum[i] * sum[i];
      if (norm == 0.0) continue;
      const double inverse = 1.0 / std::sqrt(norm);
      for (uint32_t i = 0; i < dim; ++i) {
        centroids[size_t{c} * dim + i] = static_cast<float>(sum[i] * inverse);
      }
    }
  }

  const uint32_t begin = static_cast<uint32_t>(members_.size());
  generation_begin_.push_back(begin);
  centroid_codes_.insert(centroid_codes_.end(), codes.begin(), codes.end());
  centroid_steps_.insert(centroid_steps_.end(), steps.begin(), steps.end());
  members_.resize(begin + k);
  live_.resize(begin + k, 0);
  all_rows_.resize(begin + k);
  std::iota(all_rows_.begin() + begin, all_rows_.end(), begin);
}

std::vector<uint32_t> RelevanceClusters::Probe(const CodeQuery& query, size_t near_members,
                                               size_t far_members) const {
  std::vector<uint32_t> chosen;
  const uint32_t count = static_cast<uint32_t>(members_.size());
  if (count == 0 || query.zero) return chosen;
  std::vector<int32_t> dots(count);
  CentroidDots(query.quantized.data(), 0, count, dots.data());
  std::vector<float> score(count);
  for (uint32_t c = 0; c < count; ++c) score[c] = static_cast<float>(dots[c]) * centroid_steps_[c];
  std::vector<uint32_t> order(count);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return score[a] != score[b] ? score[a] > score[b] : a < b;
  });
  std::vector<bool> taken(count, false);
  size_t near = 0;
  const auto take = [&](uint32_t c, size_t& total) {
    if (taken[c]) return;
    taken[c] = true;
    chosen.push_back(c);
    total += live_[c];
  };
  // The best cluster of every generation: a small new generation must not be skipped.
  for (size_t g = 0; g < generation_begin_.size(); ++g) {
    const uint32_t begin = generation_begin_[g];
    const uint32_t end = g + 1 < generation_begin_.size() ? generation_begin_[g + 1] : count;
    uint32_t best = begin;
    for (uint32_t c = begin; c < end; ++c) best = score[c] > score[best] ? c : best;
    take(best, near);
  }
  for (size_t i = 0; i < count && near < near_members; ++i) take(order[i], near);
  size_t far = 0;
  for (size_t i = count; i-- > 0 && far < far_members;) take(order[i], far);
  return chosen;
}

}  // namespace ella::engine
