// SemanticStore: the read side (lookups, similarity, neighbourhoods, multi-hop, history).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <unordered_set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/agent_state.h"
#include "core/record_codec.h"
#include "core/validation.h"
#include "ella/base/status_macros.h"
#include "ella/base/wall_clock.h"
#include "ella/engine/core/agent_registry.h"
#include "ella/engine/core/text_embedder.h"
#include "ella/engine/episodic/episodic_store.h"
#include "ella/engine/episodic/retrieval.h"
#include "ella/engine/semantic/semantic_store.h"
#include "semantic/knowledge_search.h"
#include "semantic/name_key.h"
#include "semantic/semantic_codec.h"
#include "semantic/semantic_support.h"

namespace ella::engine {
namespace {

using ella::memory::storage::KnowledgeItemRecord;
using Clock = std::chrono::steady_clock;
/// A node slot and its weight (restart share, walk mass).
using WeightedNode = std::pair<uint32_t, double>;

uint64_t MicrosSince(Clock::time_point start) {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start).count());
}

/// Items at reached nodes scored per query, most reached nodes first: the walk's mass decays
/// geometrically with distance, so items beyond these carry almost none of it, and each scored
/// item costs a read of its record.
constexpr size_t kMaxWalkCandidates = 2048;
/// Items whose nodes seed a walk when the query names no node.
constexpr uint32_t kSimilaritySeedItems = 3;

/// Words that carry no content of their own ("where", "does", the possessive "s"): left out of
/// the multi-hop similarity query, so that a question's few content words are what is compared.
bool IsFunctionWord(const std::string& word) {
  static const std::unordered_set<std::string> kWords = {
      "a",   "an",   "the",  "of",   "at",    "in",    "on",   "to",    "for",   "with",
      "by",  "from", "is",   "are",  "was",   "were",  "be",   "been",  "do",    "does",
      "did", "has",  "have", "had",  "what",  "where", "when", "who",   "whom",  "which",
      "why", "how",  "i",    "me",   "my",    "you",   "your", "he",    "him",   "his",
      "she", "her",  "it",   "its",  "we",    "our",   "they", "their", "them",  "and",
      "or",  "s",    "that", "this", "there", "can",   "will", "would", "should"};
  return kWords.count(word) > 0;
}

struct Scored {
  uint32_t slot;
  uint64_t id;
  double similarity = 0.0, keywords = 0.0, graph = 0.0, score = 0.0;
  double similarity_normalized = 0.0, keywords_normalized = 0.0, graph_normalized = 0.0;
};

bool Better(const Scored& a, const Scored& b) {
  return a.score != b.score ? a.score > b.score : a.id > b.id;
}

/// Exact cosines of the slots' stored embeddings with `query`.
absl::StatusOr<std::vector<Scored>> ExactSimilarities(const SemanticGraph& graph,
                                                      const SemanticReader& reader,
                                                      std::span<const uint32_t> slots,
                                                      std::span<const float> query,
                                                      std::vector<KnowledgeItemRecord>* records)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  std::vector<uint64_t> ids;
  ids.reserve(slots.size());
  for (uint32_t slot : slots) ids.push_back(graph.item(slot).id);
  ASSIGN_OR_RETURN(std::vector<KnowledgeItemRecord> read, reader.Items(ids));
  std::vector<Scored> scored;
  scored.reserve(slots.size());
  std::vector<float> embedding;
  for (size_t i = 0; i < slots.size(); ++i) {
    Scored s{slots[i], ids[i]};
    if (!query.empty()) {
      if (!DecodeVector(read[i].text_embedding(), embedding) || embedding.size() != query.size()) {
        return absl::DataLossError(absl::StrCat("item ", ids[i], " has a malformed embedding"));
      }
      s.similarity = CosineSimilarity(embedding, query);
    }
    s.score = s.similarity;
    scored.push_back(s);
  }
  if (records != nullptr) *records = std::move(read);
  return scored;
}

/// The top k of `scored` as public results (records read again from the snapshot).
absl::StatusOr<std::vector<ScoredKnowledge>> Publish(const SemanticGraph& graph,
                                                     const SemanticReader& reader,
                                                     std::vector<Scored> scored, uint32_t k)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  std::sort(scored.begin(), scored.end(), Better);
  if (scored.size() > k) scored.resize(k);
  std::vector<uint64_t> ids;
  for (const Scored& s : scored) ids.push_back(s.id);
  ASSIGN_OR_RETURN(std::vector<KnowledgeItemRecord> records, reader.Items(ids));
  std::vector<ScoredKnowledge> out;
  for (size_t i = 0; i < scored.size(); ++i) {
    ScoredKnowledge r;
    r.item = PublicItem(graph, records[i], scored[i].id, false);
    r.score = scored[i].score;
    r.similarity = scored[i].similarity;
    r.graph = scored[i].graph;
    r.keywords = scored[i].keywords;
    r.keywords_normalized = scored[i].keywords_normalized;
    r.similarity_normalized = scored[i].similarity_normalized;
    r.graph_normalized = scored[i].graph_normalized;
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<uint32_t> Candidates(const SemanticGraph& graph, const CompiledKnowledgeFilter& filter)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  std::vector<uint32_t> slots;
  if (filter.matches_nothing) return slots;
  const auto& items = graph.items();
  for (uint32_t slot = 0; slot < items.size(); ++slot) {
    if (filter.Matches(graph, items[slot])) slots.push_back(slot);
  }
  return slots;
}

/// Min-max normalisation over the candidates (max = min gives 0.5, as for episodic retrieval).
template <typename Get, typename Set>
void Normalise(std::vector<Scored>& scored, Get get, Set set) {
  if (scored.empty()) return;
  double lo = get(scored[0]), hi = lo;
  for (const Scored& s : scored) {
    lo = std::min(lo, get(s));
    hi = std::max(hi, get(s));
  }
  for (Scored& s : scored) set(s, hi > lo ? (get(s) - lo) / (hi - lo) : 0.5);
}

absl::StatusOr<uint32_t> FindNodeSlot(const SemanticGraph& graph, absl::string_view name,
                                      const EngineLimits& limits, absl::string_view field)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  ASSIGN_OR_RETURN(std::string key, KeyOf(name, limits, field));
  const uint32_t slot = graph.FindNode(key);
  if (slot == SemanticGraph::kNone) {
    return absl::NotFoundError(absl::StrCat(field, ": no node named \"", name, "\""));
  }
  return slot;
}

/// An agent's graph held for reading: the shared lock is taken and the agent still exists. The
/// lock lives as long as the view; a function reading the graph through it asserts so, because
/// the compiler's lock analysis does not follow a lock that moves.
struct GraphView {
  std::shared_ptr<AgentState> agent;
  std::unique_ptr<absl::ReaderMutexLock> lock;
  const SemanticGraph* graph = nullptr;
};

absl::StatusOr<GraphView> ReadGraph(const AgentRegistry* registry, absl::string_view agent_id) {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> agent, registry->Find(agent_id));
  GraphView view;
  view.graph = &GraphOf(*agent);
  view.lock = std::make_unique<absl::ReaderMutexLock>(&view.graph->mutex());
  view.graph->mutex().AssertReaderHeld();
  if (view.graph->dropped()) return AgentNotFound(agent_id);
  view.agent = std::move(agent);
  return view;
}

/// The items with these ids, in public form, in the order given.
absl::StatusOr<std::vector<KnowledgeItem>> ItemsById(const SemanticGraph& graph,
                                                     const SemanticReader& reader,
                                                     const std::vector<uint64_t>& ids)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  ASSIGN_OR_RETURN(std::vector<KnowledgeItemRecord> records, reader.Items(ids));
  std::vector<KnowledgeItem> items;
  items.reserve(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    items.push_back(PublicItem(graph, records[i], ids[i], false));
  }
  return items;
}

}  // namespace

absl::StatusOr<SemanticNode> SemanticStore::GetNode(absl::string_view agent_id,
                                                    absl::string_view name) const {
  ASSIGN_OR_RETURN(GraphView view, ReadGraph(registry_, agent_id));
  const SemanticGraph& graph = *view.graph;
  graph.mutex().AssertReaderHeld();  // the view holds it
  const std::shared_ptr<AgentState>& agent = view.agent;
  ASSIGN_OR_RETURN(uint32_t slot, FindNodeSlot(graph, name, *limits_, "name"));
  SemanticReader reader(storage_, agent->internal_id);
  absl::StatusOr<SemanticNode> node = reader.Node(graph.node(slot).key);
  if (node.ok()) node->item_count = graph.node(slot).live_items;
  return node;
}

absl::StatusOr<std::vector<KnowledgeItem>> SemanticStore::NodeItems(absl::string_view agent_id,
                                                                    absl::string_view name) const {
  ASSIGN_OR_RETURN(GraphView view, ReadGraph(registry_, agent_id));
  const SemanticGraph& graph = *view.graph;
  graph.mutex().AssertReaderHeld();  // the view holds it
  const std::shared_ptr<AgentState>& agent = view.agent;
  ASSIGN_OR_RETURN(uint32_t slot, FindNodeSlot(graph, name, *limits_, "name"));
  std::vector<uint64_t> ids;
  for (uint32_t item : graph.node(slot).items) {
    if (graph.item(item).live) ids.push_back(graph.item(item).id);
  }
  std::sort(ids.begin(), ids.end());
  SemanticReader reader(storage_, agent->internal_id);
  return ItemsById(graph, reader, ids);
}

absl::StatusOr<std::vector<uint64_t>> SemanticStore::EventsNaming(absl::string_view agent_id,
                                                                  absl::string_view name,
                                                                  size_t max_events) const {
  ASSIGN_OR_RETURN(std::string key, KeyOf(name, *limits_, "name"));
  return episodic_->EventsNamed(
      agent_id, [&](const std::string& s) { return NameKey(s) == key; }, max_events);
}

absl::StatusOr<NodePage> SemanticStore::ListNodes(absl::string_view agent_id,
                                                  const std::vector<std::string>& types,
                                                  uint32_t page_size,
                                                  absl::string_view page_token) const {
  RETURN_IF_ERROR(ValidateStringList(types, *limits_, "types"));
  if (page_size == 0) page_size = 100;
  if (page_size > limits_->max_page_size) {
    return absl::ResourceExhaustedError(
        absl::StrCat("page_size: ", page_size, " exceeds the limit of ", limits_->max_page_size));
  }
  RETURN_IF_ERROR(ValidateString(page_token, limits_->max_short_string_bytes, "page_token"));
  ASSIGN_OR_RETURN(GraphView view, ReadGraph(registry_, agent_id));
  const SemanticGraph& graph = *view.graph;
  graph.mutex().AssertReaderHeld();  // the view holds it
  const uint32_t internal = view.agent->internal_id;
  const std::string begin = semantic_keys::TagBegin(internal, semantic_keys::kNode);
  const std::string end = semantic_keys::TagEnd(internal, semantic_keys::kNode);
  rocksdb::Slice upper(end);
  rocksdb::ReadOptions options;
  options.iterate_upper_bound = &upper;
  std::unique_ptr<rocksdb::Iterator> it = storage_->NewIterator(Family::kSemantic, options);
  NodePage page;
  for (it->Seek(semantic_keys::Node(internal, std::string(page_token))); it->Valid(); it->Next()) {
    std::string key(it->key().data() + begin.size(), it->key().size() - begin.size());
    if (!page_token.empty() && key == page_token) continue;
    ella::memory::storage::NodeRecord record;
    if (!record.ParseFromArray(it->value().data(), static_cast<int>(it->value().size()))) {
      return absl::DataLossError("malformed node record");
    }
    if (!types.empty() && std::find(types.begin(), types.end(), record.type()) == types.end()) {
      continue;
    }
    if (page.nodes.size() == page_size) {
      page.next_page_token = page.nodes.back().key;
      break;
    }
    SemanticNode node = FromNodeRecord(record, key);
    node.text_embedding.clear();
    const uint32_t slot = graph.FindNode(key);
    if (slot != SemanticGraph::kNone) node.item_count = graph.node(slot).live_items;
    page.nodes.push_back(std::move(node));
  }
  RETURN_IF_ERROR(FromRocks(it->status(), "listing nodes"));
  return page;
}

absl::StatusOr<KnowledgeResult> SemanticStore::Query(absl::string_view agent_id,
                                                     const KnowledgeQuery& query) const {
  return RankByCosine(agent_id, query, /*brute_force=*/false);
}

absl::StatusOr<KnowledgeResult> SemanticStore::QueryReference(absl::string_view agent_id,
                                                              const KnowledgeQuery& query) const {
  return RankByCosine(agent_id, query, /*brute_force=*/true);
}

absl::StatusOr<KnowledgeResult> SemanticStore::RankByCosine(absl::string_view agent_id,
                                                            const KnowledgeQuery& query,
                                                            bool brute_force) const {
  const Clock::time_point start = Clock::now();
  RETURN_IF_ERROR(ValidateTopK(query.top_k, *limits_));
  RETURN_IF_ERROR(ValidateFilter(query.filter, *limits_, "filter"));
  ASSIGN_OR_RETURN(GraphView view, ReadGraph(registry_, agent_id));
  const SemanticGraph& graph = *view.graph;
  graph.mutex().AssertReaderHeld();  // the view holds it
  ASSIGN_OR_RETURN(std::vector<float> embedding, QueryEmbedding(view.agent->embedding, query.text,
                                                                query.text_embedding, *limits_));
  if (embedding.empty()) return absl::InvalidArgumentError("text: has no words to compare");
  SemanticReader reader(storage_, view.agent->internal_id);
  const CompiledKnowledgeFilter filter(graph, query.filter, ella::WallClockMicros());
  const std::vector<uint32_t> candidates = Candidates(graph, filter);
  // The reference re-scores every candidate from its stored vector; the fast path only those
  // whose code brackets can reach the top k.
  const std::vector<uint32_t> rescored =
      brute_force ? candidates
                  : TopKContenders(graph, candidates, CodeQuery(graph.layout(), embedding),
                                   query.top_k, pool_);
  ASSIGN_OR_RETURN(std::vector<Scored> scored,
                   ExactSimilarities(graph, reader, rescored, embedding, nullptr));
  ASSIGN_OR_RETURN(std::vector<ScoredKnowledge> results,
                   Publish(graph, reader, std::move(scored), query.top_k));
  return KnowledgeResult{std::move(results), candidates.size(), MicrosSince(start)};
}

absl::StatusOr<NeighborsResult> SemanticStore::Neighbors(absl::string_view agent_id,
                                                         const NeighborsQuery& query) const {
  if (query.hops == 0) return absl::InvalidArgumentError("hops: must be at least 1");
  if (query.hops > limits_->max_hops) {
    return absl::ResourceExhaustedError(
        absl::StrCat("hops: ", query.hops, " exceeds the limit of ", limits_->max_hops));
  }
  if (query.max_nodes > limits_->max_neighbor_nodes) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "max_nodes: ", query.max_nodes, " exceeds the limit of ", limits_->max_neighbor_nodes));
  }
  const uint32_t max_nodes = query.max_nodes == 0 ? limits_->max_neighbor_nodes : query.max_nodes;
  RETURN_IF_ERROR(ValidateFilter(query.filter, *limits_, "filter"));
  ASSIGN_OR_RETURN(GraphView view, ReadGraph(registry_, agent_id));
  const SemanticGraph& graph = *view.graph;
  graph.mutex().AssertReaderHeld();  // the view holds it
  const std::shared_ptr<AgentState>& agent = view.agent;
  ASSIGN_OR_RETURN(uint32_t start, FindNodeSlot(graph, query.name, *limits_, "name"));
  const CompiledKnowledgeFilter filter(graph, query.filter, ella::WallClockMicros());

  NeighborsResult result;
  std::unordered_map<uint32_t, uint32_t> distance{{start, 0}};
  std::vector<uint32_t> frontier{start}, order{start};
  std::vector<uint32_t> crossed;  // item slots of expanded nodes
  for (uint32_t d = 0; d < query.hops && !frontier.empty(); ++d) {
    std::vector<uint32_t> next;
    for (uint32_t u : frontier) {
      for (uint32_t slot : graph.node(u).items) {
        const SemanticGraph::Item& item = graph.item(slot);
        if (filter.matches_nothing || !filter.Matches(graph, item)) continue;
        crossed.push_back(slot);
        if (item.object == SemanticGraph::kNone) continue;
        const uint32_t v = item.subject == u ? item.object : item.subject;
        if (distance.count(v) > 0) continue;
        if (order.size() >= max_nodes) {
          result.truncated = true;
          continue;
        }
        distance[v] = d + 1;
        order.push_back(v);
        next.push_back(v);
      }
    }
    frontier = std::move(next);
  }
  SemanticReader reader(storage_, agent->internal_id);
  for (uint32_t u : order) {
    ASSIGN_OR_RETURN(SemanticNode node, reader.Node(graph.node(u).key));
    node.text_embedding.clear();
    node.item_count = graph.node(u).live_items;
    result.nodes.emplace_back(std::move(node), distance[u]);
  }
  std::sort(result.nodes.begin(), result.nodes.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second < b.second : a.first.key < b.first.key;
  });
  std::vector<uint64_t> ids;
  for (uint32_t slot : crossed) {
    const SemanticGraph::Item& item = graph.item(slot);
    if (item.object != SemanticGraph::kNone && distance.count(item.object) == 0) continue;
    if (distance.count(item.subject) == 0) continue;
    ids.push_back(item.id);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  ASSIGN_OR_RETURN(std::vector<KnowledgeItem> items, ItemsById(graph, reader, ids));
  result.items = std::move(items);
  return result;
}

namespace {

/// MultiHop's inputs that need no graph: checked before any lock is taken.
absl::Status ValidateMultiHop(const MultiHopQuery& query, const EngineLimits& limits) {
  RETURN_IF_ERROR(ValidateTopK(query.top_k, limits));
  RETURN_IF_ERROR(ValidateFilter(query.filter, limits, "filter"));
  RETURN_IF_ERROR(ValidateStringList(query.seeds, limits, "seeds"));
  for (const auto& [w, field] : {std::pair{query.similarity_weight, "weights.similarity"},
                                 std::pair{query.keyword_weight, "weights.keywords"},
                                 std::pair{query.graph_weight, "weights.graph"}}) {
    if (!std::isfinite(w) || w < 0.0) {
      return absl::InvalidArgumentError(absl::StrCat(field, ": must be finite and >= 0"));
    }
  }
  if (query.similarity_weight == 0.0 && query.keyword_weight == 0.0 && query.graph_weight == 0.0) {
    return absl::InvalidArgumentError("weights: at least one must be positive");
  }
  if (!std::isfinite(query.restart_probability) || query.restart_probability <= 0.0 ||
      query.restart_probability >= 1.0) {
    return absl::InvalidArgumentError("restart_probability: must be in (0, 1)");
  }
  return ValidateString(query.text, limits.max_text_bytes, "text");
}

/// Where a walk starts, and what the text asks besides the names it mentions.
struct QuerySeeds {
  std::vector<uint32_t> slots;       ///< node slots, in order of mention, each once
  std::vector<std::string> content;  ///< the text's own words: names and function words aside

  void Add(uint32_t slot) {
    if (std::find(slots.begin(), slots.end(), slot) == slots.end()) slots.push_back(slot);
  }
};

/// The names given as seeds and those the text mentions; NOT_FOUND for a seed the graph lacks.
absl::StatusOr<QuerySeeds> FindSeeds(const SemanticGraph& graph, const MultiHopQuery& query,
                                     const EngineLimits& limits)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  QuerySeeds seeds;
  for (size_t i = 0; i < query.seeds.size(); ++i) {
    ASSIGN_OR_RETURN(uint32_t slot,
                     FindNodeSlot(graph, query.seeds[i], limits, absl::StrCat("seeds[", i, "]")));
    seeds.Add(slot);
  }
  const std::vector<std::string> words = NameWords(query.text);
  std::vector<bool> covered(words.size(), false);
  for (const NameMention& m : FindMentions(words, [&](const std::string& key) {
         graph.mutex().AssertReaderHeld();
         return graph.FindNode(key) != SemanticGraph::kNone;
       })) {
    seeds.Add(graph.FindNode(m.key));
    for (size_t w = m.first_word; w < m.first_word + m.word_count; ++w) covered[w] = true;
  }
  for (size_t w = 0; w < words.size(); ++w) {
    if (!covered[w] && !IsFunctionWord(words[w]) &&
        std::find(seeds.content.begin(), seeds.content.end(), words[w]) == seeds.content.end()) {
      seeds.content.push_back(words[w]);
    }
  }
  return seeds;
}

/// The walk's restart distribution, summing to 1: the seeds evenly or, when the query names no
/// node, the nodes of the items most similar to the text (which then become the seeds),
/// weighted by similarity.
absl::StatusOr<std::vector<WeightedNode>> RestartWeights(const SemanticGraph& graph,
                                                         const SemanticReader& reader,
                                                         QuerySeeds& seeds,
                                                         const std::vector<uint32_t>& by_similarity,
                                                         const std::vector<float>& embedding)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  std::vector<WeightedNode> weights;
  if (seeds.slots.empty()) {
    if (by_similarity.empty() && embedding.empty()) {
      return absl::InvalidArgumentError(
          "text: names no known node and has nothing to compare; give seeds or text");
    }
    ASSIGN_OR_RETURN(std::vector<Scored> top,
                     ExactSimilarities(graph, reader, by_similarity, embedding, nullptr));
    std::sort(top.begin(), top.end(), Better);
    if (top.size() > kSimilaritySeedItems) top.resize(kSimilaritySeedItems);
    for (const Scored& s : top) {
      const double w = std::max(s.similarity, 1e-6);
      const SemanticGraph::Item& item = graph.item(s.slot);
      seeds.Add(item.subject);
      weights.emplace_back(item.subject, w);
      if (item.object != SemanticGraph::kNone) {
        seeds.Add(item.object);
        weights.emplace_back(item.object, w);
      }
    }
  } else {
    for (uint32_t slot : seeds.slots) weights.emplace_back(slot, 1.0);
  }
  double total = 0.0;
  for (const auto& [slot, w] : weights) total += w;
  for (auto& [slot, w] : weights) w /= total > 0.0 ? total : 1.0;
  return weights;
}

/// Nodes the walk reached, most reached first (ties by slot).
std::vector<WeightedNode> MostReached(const std::unordered_map<uint32_t, double>& mass) {
  std::vector<WeightedNode> reached(mass.begin(), mass.end());
  std::sort(reached.begin(), reached.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
  return reached;
}

/// The items to score: those at reached nodes that pass the filter, most reached nodes first
/// (up to kMaxWalkCandidates), plus the most similar items.
std::vector<uint32_t> WalkCandidates(const SemanticGraph& graph,
                                     const std::vector<WeightedNode>& reached,
                                     const CompiledKnowledgeFilter& filter,
                                     const std::vector<uint32_t>& by_similarity)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  std::unordered_set<uint32_t> chosen;
  std::vector<uint32_t> slots;
  for (const auto& [node, m] : reached) {
    if (slots.size() >= kMaxWalkCandidates) break;
    for (uint32_t slot : graph.node(node).items) {
      if (!filter.matches_nothing && filter.Matches(graph, graph.item(slot)) &&
          chosen.insert(slot).second) {
        slots.push_back(slot);
      }
    }
  }
  for (uint32_t slot : by_similarity) {
    if (chosen.insert(slot).second) slots.push_back(slot);
  }
  return slots;
}

/// The keyword criterion: the share of the content words (at most 64) each item matches. Which
/// words each part of an item matches is a bit mask computed once per predicate and node: the
/// item's words are its predicate, its nodes' names and types and its literal value.
void ScoreKeywords(const SemanticGraph& graph, std::vector<std::string> content,
                   std::vector<Scored>& scored) ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  if (content.size() > 64) content.resize(64);
  const auto mask_of = [&](const std::vector<std::string>& item_words) {
    uint64_t mask = 0;
    for (size_t c = 0; c < content.size(); ++c) {
      for (const std::string& w : item_words) {
        if (WordsMatch(content[c], w)) {
          mask |= uint64_t{1} << c;
          break;
        }
      }
    }
    return mask;
  };
  std::unordered_map<uint32_t, uint64_t> predicate_masks, node_masks;
  const auto predicate_mask = [&](uint32_t predicate) {
    graph.mutex().AssertReaderHeld();
    auto [it, inserted] = predicate_masks.try_emplace(predicate, 0);
    if (inserted) it->second = mask_of(NameWords(graph.predicate_name(predicate)));
    return it->second;
  };
  const auto node_mask = [&](uint32_t node) -> uint64_t {
    graph.mutex().AssertReaderHeld();
    if (node == SemanticGraph::kNone) return 0;
    auto [it, inserted] = node_masks.try_emplace(node, 0);
    if (inserted) {
      std::vector<std::string> node_words = NameWords(graph.node(node).key);
      for (std::string& t : NameWords(graph.node(node).type)) node_words.push_back(std::move(t));
      it->second = mask_of(node_words);
    }
    return it->second;
  };
  for (Scored& s : scored) {
    const SemanticGraph::Item& item = graph.item(s.slot);
    uint64_t mask =
        predicate_mask(item.predicate) | node_mask(item.subject) | node_mask(item.object);
    if (!item.literal.empty()) mask |= mask_of(NameWords(item.literal));
    s.keywords =
        static_cast<double>(__builtin_popcountll(mask)) / static_cast<double>(content.size());
  }
}

/// The weighted mean of the normalised criteria; INVALID_ARGUMENT when no weight applies.
absl::Status CombineCriteria(std::vector<Scored>& scored, double ws, double wk, double wg) {
  Normalise(
      scored, [](const Scored& s) { return s.similarity; },
      [](Scored& s, double v) { s.similarity_normalized = v; });
  Normalise(
      scored, [](const Scored& s) { return s.graph; },
      [](Scored& s, double v) { s.graph_normalized = v; });
  Normalise(
      scored, [](const Scored& s) { return s.keywords; },
      [](Scored& s, double v) { s.keywords_normalized = v; });
  if (ws + wk + wg == 0.0) {
    return absl::InvalidArgumentError(
        "weights.graph: must be positive when the text leaves nothing to compare");
  }
  for (Scored& s : scored) {
    s.score =
        (ws * s.similarity_normalized + wk * s.keywords_normalized + wg * s.graph_normalized) /
        (ws + wk + wg);
  }
  return absl::OkStatus();
}

/// The most reached nodes other than the seeds, at most top_k, as reported with a result.
absl::StatusOr<std::vector<std::pair<SemanticNode, double>>> ReachedNodes(
    const SemanticGraph& graph, const SemanticReader& reader,
    const std::vector<WeightedNode>& reached, const std::vector<uint32_t>& seeds, uint32_t top_k)
    ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  std::vector<std::pair<SemanticNode, double>> nodes;
  for (const auto& [node, m] : reached) {
    if (nodes.size() >= top_k) break;
    if (std::find(seeds.begin(), seeds.end(), node) != seeds.end()) continue;
    if (m <= 0.0) continue;
    ASSIGN_OR_RETURN(SemanticNode n, reader.Node(graph.node(node).key));
    n.text_embedding.clear();
    n.item_count = graph.node(node).live_items;
    nodes.emplace_back(std::move(n), m);
  }
  return nodes;
}

}  // namespace

absl::StatusOr<MultiHopResult> SemanticStore::MultiHop(absl::string_view agent_id,
                                                       const MultiHopQuery& query) const {
  const Clock::time_point start = Clock::now();
  RETURN_IF_ERROR(ValidateMultiHop(query, *limits_));
  ASSIGN_OR_RETURN(GraphView view, ReadGraph(registry_, agent_id));
  const SemanticGraph& graph = *view.graph;
  graph.mutex().AssertReaderHeld();  // the view holds it
  const EmbeddingSpec& spec = view.agent->embedding;
  RETURN_IF_ERROR(ValidateEmbedding(query.text_embedding, spec.text_dim, "text_embedding"));
  SemanticReader reader(storage_, view.agent->internal_id);

  // Seeds: the names given and those the text mentions; the similarity criterion compares the
  // rest of the text, since the graph term already accounts for the names.
  ASSIGN_OR_RETURN(QuerySeeds seeds, FindSeeds(graph, query, *limits_));
  std::vector<float> embedding = query.text_embedding;
  if (embedding.empty() && spec.text_model == kBuiltinTextModel) {
    embedding = HashedTextEmbedder(spec.text_dim).Embed(absl::StrJoin(seeds.content, " "));
  }
  const bool use_similarity = !embedding.empty() && query.similarity_weight > 0.0;

  const CompiledKnowledgeFilter filter(graph, query.filter, ella::WallClockMicros());
  std::vector<uint32_t> by_similarity;
  std::optional<CodeQuery> code_query;
  if (!embedding.empty()) {
    code_query.emplace(graph.layout(), embedding);
    by_similarity = TopKContenders(graph, Candidates(graph, filter), *code_query,
                                   std::max(query.top_k, kSimilaritySeedItems), pool_);
  }
  ASSIGN_OR_RETURN(std::vector<WeightedNode> restart,
                   RestartWeights(graph, reader, seeds, by_similarity, embedding));

  // The walk follows every item valid as of the query, whatever the result filter keeps.
  KnowledgeFilter validity;
  validity.valid_at = query.filter.valid_at;
  validity.known_at = query.filter.known_at;
  validity.any_validity = query.filter.any_validity;
  const CompiledKnowledgeFilter walk_filter(graph, validity, filter.valid_at);
  WalkParams params;
  params.restart = query.restart_probability;
  const std::unordered_map<uint32_t, double> mass =
      ArrivedWalkMass(graph, restart, walk_filter, params);
  const std::vector<WeightedNode> reached = MostReached(mass);

  // Every criterion comes from memory; records are read only for the results. Similarity is
  // the middle of the level-2 bracket of the codes (within about 0.005 of the exact cosine).
  const auto mass_of = [&](uint32_t node) {
    auto it = mass.find(node);
    return it == mass.end() ? 0.0 : it->second;
  };
  std::vector<Scored> scored;
  for (uint32_t slot : WalkCandidates(graph, reached, filter, by_similarity)) {
    const SemanticGraph::Item& item = graph.item(slot);
    Scored s{slot, item.id};
    if (use_similarity) {
      const Bounds b = Level2Bounds(*code_query, graph.params(slot), graph.codes(slot));
      s.similarity = (b.lo + b.hi) / 2;
    }
    s.graph = std::max(mass_of(item.subject),
                       item.object == SemanticGraph::kNone ? 0.0 : mass_of(item.object));
    scored.push_back(s);
  }
  const bool use_keywords = !seeds.content.empty() && query.keyword_weight > 0.0;
  if (use_keywords) ScoreKeywords(graph, seeds.content, scored);
  RETURN_IF_ERROR(CombineCriteria(scored, use_similarity ? query.similarity_weight : 0.0,
                                  use_keywords ? query.keyword_weight : 0.0, query.graph_weight));

  MultiHopResult result;
  result.candidates = scored.size();
  ASSIGN_OR_RETURN(result.results, Publish(graph, reader, std::move(scored), query.top_k));
  for (uint32_t slot : seeds.slots) result.seeds.push_back(graph.node(slot).key);
  ASSIGN_OR_RETURN(result.nodes, ReachedNodes(graph, reader, reached, seeds.slots, query.top_k));
  result.elapsed_us = MicrosSince(start);
  return result;
}

absl::StatusOr<std::vector<KnowledgeItem>> SemanticStore::History(
    absl::string_view agent_id, absl::string_view subject, absl::string_view predicate) const {
  if (predicate.empty()) return absl::InvalidArgumentError("predicate: required");
  RETURN_IF_ERROR(ValidateString(predicate, limits_->max_short_string_bytes, "predicate"));
  ASSIGN_OR_RETURN(GraphView view, ReadGraph(registry_, agent_id));
  const SemanticGraph& graph = *view.graph;
  graph.mutex().AssertReaderHeld();  // the view holds it
  const std::shared_ptr<AgentState>& agent = view.agent;
  ASSIGN_OR_RETURN(uint32_t slot, FindNodeSlot(graph, subject, *limits_, "subject"));
  const uint32_t predicate_id = graph.FindPredicate(predicate);
  std::vector<uint32_t> slots;
  for (uint32_t item : graph.node(slot).items) {
    const SemanticGraph::Item& i = graph.item(item);
    if (i.live && i.subject == slot && i.predicate == predicate_id) slots.push_back(item);
  }
  std::sort(slots.begin(), slots.end(), [&](uint32_t a, uint32_t b) {
    graph.mutex().AssertReaderHeld();
    const SemanticGraph::Item &x = graph.item(a), &y = graph.item(b);
    if (x.valid_from != y.valid_from) return x.valid_from < y.valid_from;
    if (x.learned_at != y.learned_at) return x.learned_at < y.learned_at;
    return x.id < y.id;
  });
  std::vector<uint64_t> ids;
  for (uint32_t s : slots) ids.push_back(graph.item(s).id);
  SemanticReader reader(storage_, agent->internal_id);
  return ItemsById(graph, reader, ids);
}

}  // namespace ella::engine
