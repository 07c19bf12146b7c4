#pragma once

// The search parts of semantic memory, over a SemanticGraph held shared.
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "index/search_pool.h"
#include "index/vector_code.h"
#include "semantic/semantic_graph.h"

namespace ella::engine {

/// The candidate item slots whose cosine with the query can still be among the k largest: the
/// level-1 brackets of every candidate, then level-2 brackets of the survivors, each pruned
/// against the k-th largest lower bound. The exact top k (ties included) is among them.
/// `pool` (may be null) shares the level-1 scan of many candidates among its threads.
std::vector<uint32_t> TopKContenders(const SemanticGraph& graph,
                                     std::span<const uint32_t> candidates, const CodeQuery& query,
                                     uint32_t k, SearchPool* pool = nullptr)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex());

/// Whether two lower-cased words are forms of one another: equal, or the shorter (of at least
/// four letters) begins the longer ("meet", "meets", "meeting"; "live", "lived").
bool WordsMatch(const std::string& a, const std::string& b);

/// Personalised PageRank by forward push (Andersen, Chung and Lang, 2006): a walk that starts at
/// the seeds, follows items between nodes (weighted by confidence, only those `filter` passes)
/// and jumps back to the seeds with probability `restart` per step. Pushing stops once every
/// node's residual is below epsilon times its weighted degree, so the work is bounded by about
/// 1 / (restart * epsilon) pushes whatever the graph's size, and each node's estimate is within
/// epsilon * degree of the true value.
struct WalkParams {
  double restart = 0.25;
  double epsilon = 1e-4;
  size_t max_edge_visits = 4u << 20;  ///< hard stop for hub-heavy graphs
};

/// Mass per node slot that arrived over edges, i.e. PageRank minus the restart share.
std::unordered_map<uint32_t, double> ArrivedWalkMass(
    const SemanticGraph& graph, const std::vector<std::pair<uint32_t, double>>& seeds,
    const CompiledKnowledgeFilter& filter, const WalkParams& params)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex());

}  // namespace ella::engine
