// The reference scorer (DESIGN section 5): a direct, unoptimised transcription of the paper's
// retrieval formula. Every accelerated path is tested against it, so clarity wins over speed.
#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/status/status.h"
#include "ella/engine/retrieval.h"

namespace ella::engine {
namespace {

/// Running minimum and maximum of one criterion over the candidates.
struct Extremes {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    min = std::min(min, v);
    max = std::max(max, v);
  }
  double Normalize(double v) const { return max == min ? 0.5 : (v - min) / (max - min); }
};

double Proximity(const ScoringQuery& query, const ScoringCandidate& candidate) {
  if (!candidate.location) return 0.0;  // unknown position: infinitely far away
  const double dx = candidate.location->x - query.location->x;
  const double dy = candidate.location->y - query.location->y;
  const double dz = candidate.location->z - query.location->z;
  return 1.0 / (std::sqrt(dx * dx + dy * dy + dz * dz) + query.params.epsilon_m);
}

double Relevance(const ScoringQuery& query, const ScoringCandidate& candidate) {
  double sum = 0.0;
  int shared = 0;
  if (!query.text_embedding.empty() && !candidate.text_embedding.empty()) {
    sum += CosineSimilarity(query.text_embedding, candidate.text_embedding);
    ++shared;
  }
  if (!query.image_embedding.empty() && !candidate.image_embedding.empty()) {
    sum += CosineSimilarity(query.image_embedding, candidate.image_embedding);
    ++shared;
  }
  return shared == 0 ? 0.0 : sum / shared;
}

double Recency(const ScoringQuery& query, const ScoringCandidate& candidate) {
  // An event last accessed after t_q counts as just accessed; this keeps recency in (0, 1].
  const double hours =
      std::max<double>(0.0, static_cast<double>(query.time - candidate.last_accessed_at)) /
      kMicrosPerHour;
  return std::exp(-query.params.recency_decay_per_hour * hours);
}

}  // namespace

double CosineSimilarity(std::span<const float> a, std::span<const float> b) {
  double dot = 0.0, norm_a = 0.0, norm_b = 0.0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    dot += static_cast<double>(a[i]) * b[i];
    norm_a += static_cast<double>(a[i]) * a[i];
    norm_b += static_cast<double>(b[i]) * b[i];
  }
  if (norm_a == 0.0 || norm_b == 0.0) return 0.0;
  return dot / (std::sqrt(norm_a) * std::sqrt(norm_b));
}

absl::StatusOr<Ranking> ScoreReference(const ScoringQuery& query,
                                       std::span<const ScoringCandidate> candidates) {
  Ranking ranking;
  ranking.proximity_used = query.location.has_value();
  ranking.relevance_used = !query.text_embedding.empty() || !query.image_embedding.empty();
  const RetrievalParams& p = query.params;
  const double weight_sum = (ranking.proximity_used ? p.proximity_weight : 0.0) +
                            (ranking.relevance_used ? p.relevance_weight : 0.0) + p.recency_weight;
  if (!(weight_sum > 0.0)) {
    return absl::InvalidArgumentError("weights: every criterion present in the query has weight 0");
  }

  // Steps 2 and 3: raw criteria and their extremes over all candidates. Kept as plain arrays:
  // only the top k become ScoredEvents.
  const size_t n = candidates.size();
  std::vector<double> proximity(ranking.proximity_used ? n : 0);
  std::vector<double> relevance(ranking.relevance_used ? n : 0);
  std::vector<double> recency(n);
  Extremes proximity_range, relevance_range, recency_range;
  for (size_t i = 0; i < n; ++i) {
    if (ranking.proximity_used) proximity_range.Add(proximity[i] = Proximity(query, candidates[i]));
    if (ranking.relevance_used) relevance_range.Add(relevance[i] = Relevance(query, candidates[i]));
    recency_range.Add(recency[i] = Recency(query, candidates[i]));
  }

  // Step 4: weighted mean of the normalised criteria that are present.
  std::vector<double> score(n);
  for (size_t i = 0; i < n; ++i) {
    double total = 0.0;
    if (ranking.proximity_used)
      total += p.proximity_weight * proximity_range.Normalize(proximity[i]);
    if (ranking.relevance_used)
      total += p.relevance_weight * relevance_range.Normalize(relevance[i]);
    total += p.recency_weight * recency_range.Normalize(recency[i]);
    score[i] = total / weight_sum;
  }

  // Step 5: top k by score, ties to the newer event id.
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  const auto better = [&](size_t a, size_t b) {
    if (score[a] != score[b]) return score[a] > score[b];
    return candidates[a].event_id > candidates[b].event_id;
  };
  const size_t k = std::min<size_t>(query.top_k, n);
  std::partial_sort(order.begin(), order.begin() + static_cast<ptrdiff_t>(k), order.end(), better);
  ranking.top.reserve(k);
  for (size_t rank = 0; rank < k; ++rank) {
    const size_t i = order[rank];
    RankedCandidate& ranked = ranking.top.emplace_back();
    ranked.index = i;
    ScoredEvent& s = ranked.scored;
    s.event.event_id = candidates[i].event_id;
    s.score = score[i];
    if (ranking.proximity_used) {
      s.proximity = proximity[i];
      s.proximity_normalized = proximity_range.Normalize(proximity[i]);
    }
    if (ranking.relevance_used) {
      s.relevance = relevance[i];
      s.relevance_normalized = relevance_range.Normalize(relevance[i]);
    }
    s.recency = recency[i];
    s.recency_normalized = recency_range.Normalize(recency[i]);
  }
  return ranking;
}

}  // namespace ella::engine
