#include "knowledge_search.h"

#include <algorithm>
#include <deque>

#include "code_kernels.h"

namespace ella::engine {
namespace {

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
                                     uint32_t k) {
  if (candidates.size() <= k) return {candidates.begin(), candidates.end()};
  const CodeLayout& layout = graph.layout();
  std::vector<int32_t> dots(candidates.size());
  kernels::Int8DotBatch()(graph.all_codes().data(), layout.code_bytes(), candidates.data(),
                          candidates.size(), query.quantized.data(), layout.padded_dim,
                          dots.data());
  std::vector<Bounds> level1(candidates.size());
  std::vector<double> lows(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) {
    level1[i] = Level1Bounds(query, graph.params(candidates[i]), dots[i]);
    lows[i] = level1[i].lo;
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

double KeywordScore(const std::vector<std::string>& query_words,
                    const std::vector<std::string>& item_words) {
  if (query_words.empty()) return 0.0;
  size_t matched = 0;
  for (const std::string& q : query_words) {
    for (const std::string& w : item_words) {
      if (WordsMatch(q, w)) {
        ++matched;
        break;
      }
    }
  }
  return static_cast<double>(matched) / static_cast<double>(query_words.size());
}

std::unordered_map<uint32_t, double> ArrivedWalkMass(
    const SemanticGraph& graph, const std::vector<std::pair<uint32_t, double>>& seeds,
    const CompiledKnowledgeFilter& filter, const WalkParams& params) {
  std::unordered_map<uint32_t, double> estimate, residual, degree;
  const auto degree_of = [&](uint32_t node) {
    auto [it, inserted] = degree.emplace(node, 0.0);
    if (inserted) {
      for (uint32_t slot : graph.node(node).items) {
        const SemanticGraph::Item& item = graph.item(slot);
        if (item.object == SemanticGraph::kNone || item.object == item.subject) continue;
        if (filter.Matches(graph, item)) it->second += item.confidence;
      }
    }
    return it->second;
  };
  std::deque<uint32_t> queue;
  std::unordered_map<uint32_t, bool> queued;
  for (const auto& [node, weight] : seeds) {
    residual[node] += weight;
    if (!queued[node]) {
      queued[node] = true;
      queue.push_back(node);
    }
  }
  size_t visits = 0;
  while (!queue.empty() && visits < params.max_edge_visits) {
    const uint32_t u = queue.front();
    queue.pop_front();
    queued[u] = false;
    const double r = residual[u];
    const double d = degree_of(u);
    if (d == 0.0) {  // dangling: the walk can only restart, which keeps the mass here
      estimate[u] += r;
      residual[u] = 0.0;
      continue;
    }
    if (r < params.epsilon * d) continue;
    estimate[u] += params.restart * r;
    residual[u] = 0.0;
    const double spread = (1.0 - params.restart) * r / d;
    for (uint32_t slot : graph.node(u).items) {
      const SemanticGraph::Item& item = graph.item(slot);
      ++visits;
      if (item.object == SemanticGraph::kNone || item.object == item.subject) continue;
      if (!filter.Matches(graph, item)) continue;
      const uint32_t v = item.subject == u ? item.object : item.subject;
      double& rv = residual[v];
      rv += spread * item.confidence;
      if (!queued[v] && rv >= params.epsilon * degree_of(v)) {
        queued[v] = true;
        queue.push_back(v);
      }
    }
  }
  // What a seed holds beyond its restart share arrived over edges.
  for (const auto& [node, weight] : seeds) {
    auto it = estimate.find(node);
    if (it != estimate.end()) it->second = std::max(0.0, it->second - params.restart * weight);
  }
  return estimate;
}

}  // namespace ella::engine
