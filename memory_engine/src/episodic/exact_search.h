#pragma once

#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/engine/episodic/retrieval.h"
#include "episodic/event_index.h"
#include "episodic/event_reader.h"
#include "index/search_pool.h"

namespace ella::engine {

/// A query against one agent's EventIndex: the scorer's query plus the filter.
struct IndexQuery : ScoringQuery {
  EventIndex::CompiledFilter filter;
  std::function<absl::Status()> interrupted;  ///< RetrievalQuery::interrupted
};

/// Reads events' full embeddings (from the search's RocksDB snapshot) for exact re-scoring,
/// many per call; out[i] answers requests[i].
using FullVectorReader = std::function<absl::Status(std::span<const VectorRequest> requests,
                                                    std::vector<FullVectors>& out)>;

/// How much work a search did, for RetrieveStats and the benchmark.
struct SearchStats {
  uint64_t candidates = 0;  ///< events that passed the filter
  uint64_t level2 = 0;      ///< candidates whose level-2 codes were read
  uint64_t exact = 0;       ///< candidates re-scored from their full vectors
};

/// Exact mode: the reference scorer's ranking (same ids, order and scores) found with bounds.
/// Proximity and recency are computed exactly for every candidate; relevance is bracketed by a
/// scan of the level-1 codes, the brackets that can still decide the relevance extremes or the
/// top k are narrowed with level-2 codes, and only what can still change the answer is
/// re-scored from full vectors.
absl::StatusOr<Ranking> SearchExact(const EventIndex& index, const IndexQuery& query,
                                    const FullVectorReader& read_vectors, SearchPool* pool,
                                    SearchStats* stats) ABSL_SHARED_LOCKS_REQUIRED(index.mutex());

}  // namespace ella::engine
