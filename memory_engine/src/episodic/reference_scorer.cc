// The reference scorer (DESIGN section 5): a direct, unoptimised transcription of the paper's
// retrieval formula. Every accelerated path is tested against it, so clarity wins over speed.
#include <algorithm>
#include <cmath>

#include "absl/status/status.h"
#include "ella/base/status_macros.h"
#include "ella/engine/episodic/retrieval.h"
#include "episodic/criteria.h"

namespace ella::engine {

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
  const RetrievalParams& p = query.params;
  const criteria::Combination combination =
      criteria::Combination::Of(p, query.location.has_value(),
                                !query.text_embedding.empty() || !query.image_embedding.empty());
  RETURN_IF_ERROR(combination.Check());
  Ranking ranking;
  ranking.proximity_used = combination.proximity_used;
  ranking.relevance_used = combination.relevance_used;

  // Steps 2 and 3: raw criteria and their extremes over all candidates.
  const size_t n = candidates.size();
  std::vector<criteria::Raw> raw(n);
  criteria::Ranges ranges;
  for (size_t i = 0; i < n; ++i) {
    const ScoringCandidate& c = candidates[i];
    if (combination.proximity_used) {
      // An event without a location is infinitely far away.
      raw[i].proximity =
          c.location ? criteria::Proximity(*query.location, *c.location, p.epsilon_m) : 0.0;
      ranges.proximity.Add(raw[i].proximity);
    }
    if (combination.relevance_used) {
      raw[i].relevance = criteria::Relevance(query.text_embedding, c.text_embedding,
                                             query.image_embedding, c.image_embedding);
      ranges.relevance.Add(raw[i].relevance);
    }
    raw[i].recency = criteria::Recency(query.time, c.last_accessed_at, p.recency_decay_per_hour);
    ranges.recency.Add(raw[i].recency);
  }

  // Step 4: weighted mean of the normalised criteria that are present.
  std::vector<double> score(n);
  for (size_t i = 0; i < n; ++i) score[i] = criteria::ScoreOf(p, combination, ranges, raw[i]);

  // Step 5: top k by score, ties to the newer event id.
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  const auto better = [&](size_t a, size_t b) {
    return criteria::Better(score[a], candidates[a].event_id, score[b], candidates[b].event_id);
  };
  const size_t k = std::min<size_t>(query.top_k, n);
  std::partial_sort(order.begin(), order.begin() + static_cast<ptrdiff_t>(k), order.end(), better);
  ranking.top.reserve(k);
  for (size_t rank = 0; rank < k; ++rank) {
    const size_t i = order[rank];
    ranking.top.push_back(RankedCandidate{
        i, criteria::MakeScored(candidates[i].event_id, p, combination, ranges, raw[i])});
  }
  return ranking;
}

}  // namespace ella::engine
