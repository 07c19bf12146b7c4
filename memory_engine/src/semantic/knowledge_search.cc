#include "semantic/knowledge_search.h"

#include <algorithm>
#include <deque>

#include "index/code_kernels.h"

namespace ella::engine {
namespace {

/// Candidates per task of the level-1 scan (the episodic index's chunk size).
constexpr size_t kScanBlock = 4096;

/// The k-th largest value (the smallest when there are fewer than k).
double KthLargest(std::vector<double> values, uint32_t k) {
  if (values.empty()) return 0.0;
  const size_t index = std::min<size_t>(k, values.size()) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<ptrdiff_t>(index), values.end(),
                   std::greater<>());
  return values[index];
}

}  // namespace

std::vector<uint32_t> TopKContenders(const SemanticGraph& graph,
                                     std::span<const uint32_t> candidates, const CodeQuery& query,
                                     uint32_t k, SearchPool* pool)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  if (candidates.size() <= k) return {candidates.begin(), candidates.end()};
  const CodeLayout& layout = graph.layout();
  std::vector<int32_t> dots(candidates.size());
  std::vector<Bounds> level1(candidates.size());
  std::vector<double> lows(candidates.size());
  const auto scan = [&](size_t block) {
    graph.mutex().AssertReaderHeld();  // by the caller, for the helpers too
    const size_t begin = block * kScanBlock;
    const size_t end = std::min(candidates.size(), begin + kScanBlock);
    kernels::Int8DotBatch()(graph.all_codes().data(), layout.code_bytes(),
                            candidates.data() + begin, end - begin, query.quantized.data(),
                            layout.padded_dim, dots.data() + begin);
    for (size_t i = begin; i < end; ++i) {
      level1[i] = Level1Bounds(query, graph.params(candidates[i]), dots[i]);
      lows[i] = level1[i].lo;
    }
  };
  const size_t blocks = (candidates.size() + kScanBlock - 1) / kScanBlock;
  if (pool != nullptr && blocks >= kMinChunksForHelpers) {
    pool->ParallelFor(blocks, scan);
  } else {
    for (size_t b = 0; b < blocks; ++b) scan(b);
  }
  const double threshold1 = KthLargest(std::move(lows), k);
  std::vector<uint32_t> survivors;
  std::vector<Bounds> level2;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (level1[i].hi < threshold1) continue;
    survivors.push_back(candidates[i]);
    level2.push_back(Level2Bounds(query, graph.params(candidates[i]), graph.codes(candidates[i])));
  }
  if (survivors.size() <= k) return survivors;
  std::vector<double> lows2;
  lows2.reserve(level2.size());
  for (const Bounds& b : level2) lows2.push_back(b.lo);
  const double threshold2 = KthLargest(std::move(lows2), k);
  std::vector<uint32_t> contenders;
  for (size_t i = 0; i < survivors.size(); ++i) {
    if (level2[i].hi >= threshold2) contenders.push_back(survivors[i]);
  }
  return contenders;
}

bool WordsMatch(const std::string& a, const std::string& b) {
  if (a == b) return true;
  const std::string& shorter = a.size() < b.size() ? a : b;
  const std::string& longer = a.size() < b.size() ? b : a;
  return shorter.size() >= 4 && longer.compare(0, shorter.size(), shorter) == 0;
}

std::unordered_map<uint32_t, double> ArrivedWalkMass(
    const SemanticGraph& graph, const std::vector<std::pair<uint32_t, double>>& seeds,
    const CompiledKnowledgeFilter& filter, const WalkParams& params)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  // Dense per-node state (the graph's node count, a few dozen bytes each) and each touched
  // node's edges listed once, so a push costs its edges and not a filter check per item.
  struct NodeState {
    double estimate = 0.0, residual = 0.0, degree = -1.0;  ///< degree < 0: edges not listed yet
    uint32_t edges_begin = 0, edges_end = 0;
    bool queued = false;
  };
  std::vector<NodeState> state(graph.nodes().size());
  std::vector<std::pair<uint32_t, float>> edges;
  std::vector<uint32_t> touched;
  const auto list_edges = [&](uint32_t node) -> NodeState& {
    graph.mutex().AssertReaderHeld();
    NodeState& n = state[node];
    if (n.degree >= 0.0) return n;
    touched.push_back(node);
    n.degree = 0.0;
    n.edges_begin = static_cast<uint32_t>(edges.size());
    for (uint32_t slot : graph.node(node).items) {
      const SemanticGraph::Item& item = graph.item(slot);
      if (item.object == SemanticGraph::kNone || item.object == item.subject) continue;
      if (!filter.Matches(graph, item)) continue;
      edges.emplace_back(item.subject == node ? item.object : item.subject, item.confidence);
      n.degree += item.confidence;
    }
    n.edges_end = static_cast<uint32_t>(edges.size());
    return n;
  };
  std::deque<uint32_t> queue;
  for (const auto& [node, weight] : seeds) {
    NodeState& n = list_edges(node);
    n.residual += weight;
    if (!n.queued) {
      n.queued = true;
      queue.push_back(node);
    }
  }
  size_t visits = 0;
  while (!queue.empty() && visits < params.max_edge_visits) {
    const uint32_t u = queue.front();
    queue.pop_front();
    NodeState& nu = state[u];
    nu.queued = false;
    const double r = nu.residual;
    if (nu.degree == 0.0) {  // dangling: the walk can only restart, which keeps the mass here
      nu.estimate += r;
      nu.residual = 0.0;
      continue;
    }
    if (r < params.epsilon * nu.degree) continue;
    nu.estimate += params.restart * r;
    nu.residual = 0.0;
    const double spread = (1.0 - params.restart) * r / nu.degree;
    for (uint32_t e = nu.edges_begin; e < nu.edges_end; ++e) {
      ++visits;
      const auto [v, weight] = edges[e];
      NodeState& nv = list_edges(v);  // may grow `edges`, never `state`
      nv.residual += spread * weight;
      if (!nv.queued && nv.residual >= params.epsilon * nv.degree) {
        nv.queued = true;
        queue.push_back(v);
      }
    }
  }
  // What a seed holds beyond its restart share arrived over edges.
  for (const auto& [node, weight] : seeds) {
    state[node].estimate = std::max(0.0, state[node].estimate - params.restart * weight);
  }
  std::unordered_map<uint32_t, double> mass;
  for (uint32_t node : touched) {
    if (state[node].estimate > 0.0) mass.emplace(node, state[node].estimate);
  }
  return mass;
}

}  // namespace ella::engine
