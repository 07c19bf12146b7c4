#pragma once

#include "episodic/exact_search.h"

namespace ella::engine {

/// Approximate mode: scores a shortlist instead of every candidate. The shortlist is what can
/// plausibly rank high under the paper's formula: the events nearest the query location (a
/// grid lookup), the most recently created and the most recently retrieved events, the members
/// of the relevance clusters most and least similar to the query (relevance_clusters.h), plus
/// an even sample of the whole memory. Proximity and recency are exact; relevance comes from
/// the level-1 codes, and the best 4k of the shortlist are re-scored from their full vectors.
/// The proximity extremes are exact (the nearest events are in the shortlist, the farthest is
/// found from the grid cells' bounding boxes); the relevance and recency extremes are estimated
/// from the shortlist, so scores are close to, not equal to, exact mode's. Queries without a
/// location, and filters that leave fewer than k events in the shortlist, run in exact mode.
/// ella-bench measures the recall against exact mode.
absl::StatusOr<Ranking> SearchApproximate(const EventIndex& index, const IndexQuery& query,
                                          const FullVectorReader& read_vectors, SearchPool* pool,
                                          SearchStats* stats)
    ABSL_SHARED_LOCKS_REQUIRED(index.mutex());

}  // namespace ella::engine
