#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/strings/string_view.h"
#include "core/agent_state.h"
#include "ella/engine/semantic/semantic_types.h"
#include "ella/memory/storage/records.pb.h"
#include "index/vector_code.h"

namespace ella::engine {

/// One agent's semantic memory as searches read it, all in RAM: nodes, items as edges between
/// them, and the int8 codes of the item embeddings (vector_code.h). RocksDB holds the full
/// records, from which this is rebuilt at start-up.
///
/// Locking (FamilyState): readers hold mutex() shared for a whole query and take their RocksDB
/// snapshot under it; writers hold the agent's mutex and then mutex() exclusively around their
/// RocksDB write.
class SemanticGraph : public FamilyState {
 public:
  static constexpr uint32_t kNone = UINT32_MAX;

  struct Node {
    std::string key, name, type;
    bool live = true;
    std::vector<uint32_t> items;  ///< slots of items with this subject or object (dead included)
    uint64_t live_items = 0;
    uint64_t record_bytes = 0;  ///< of its record in RocksDB (what the byte quota counts)
  };

  struct Item {
    uint64_t id = 0;
    uint32_t subject = kNone, object = kNone;  ///< node slots; object kNone for a literal
    uint32_t predicate = 0;                    ///< interned
    KnowledgeSource source = KnowledgeSource::kObservation;
    TimeMicros learned_at = 0, valid_from = 0;
    TimeMicros valid_to = kOpenEnd;           ///< as closed now
    TimeMicros superseded_at = kOpenEnd;      ///< kOpenEnd: never closed
    TimeMicros original_valid_to = kOpenEnd;  ///< before it was closed
    float confidence = 1.0f;
    bool live = true;
    std::string literal;        ///< the literal object, up to kLiteralBytes (for keyword matching)
    uint64_t record_bytes = 0;  ///< of its record in RocksDB
  };
  static constexpr size_t kLiteralBytes = 256;

  explicit SemanticGraph(uint32_t text_dim) : layout_(text_dim) {}

  const CodeLayout& layout() const { return layout_; }

  // ---- Readers (shared lock) and writers (exclusive lock).
  /// The live node with this key, or kNone.
  uint32_t FindNode(absl::string_view key) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  /// The live item with this id, or kNone.
  uint32_t FindItem(uint64_t id) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  /// The interned predicate, or kNone when no item ever used it.
  uint32_t FindPredicate(absl::string_view predicate) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  bool IsFunctional(const std::string& predicate) const ABSL_SHARED_LOCKS_REQUIRED(mu_) {
    return functional_.count(predicate) > 0;
  }
  const std::vector<Node>& nodes() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return nodes_; }
  const std::vector<Item>& items() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return items_; }
  const Node& node(uint32_t slot) const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return nodes_[slot]; }
  const Item& item(uint32_t slot) const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return items_[slot]; }
  const std::string& predicate_name(uint32_t id) const ABSL_SHARED_LOCKS_REQUIRED(mu_) {
    return predicates_[id];
  }
  const int8_t* codes(uint32_t slot) const ABSL_SHARED_LOCKS_REQUIRED(mu_) {
    return codes_.data() + size_t{slot} * layout_.code_bytes();
  }
  const std::vector<int8_t>& all_codes() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return codes_; }
  const CodeParams& params(uint32_t slot) const ABSL_SHARED_LOCKS_REQUIRED(mu_) {
    return params_[slot];
  }
  uint64_t live_items() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return live_items_; }
  uint64_t next_item_id() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return next_item_id_; }

  // ---- Writers.
  /// Adds a node (key not live yet); returns its slot.
  uint32_t AddNode(std::string key, std::string name, std::string type)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void UpdateNode(uint32_t slot, std::string name, std::string type)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void SetNodeBytes(uint32_t slot, uint64_t bytes) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    nodes_[slot].record_bytes = bytes;
  }
  /// Marks the node dead (its items must be removed first).
  void RemoveNode(uint32_t slot) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  /// Appends an item with its codes; returns its slot.
  uint32_t AddItem(Item item, const CodeParams& params, const int8_t* codes)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void RemoveItem(uint32_t slot) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  Item& mutable_item(uint32_t slot) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return items_[slot]; }
  void SetFunctional(const std::string& predicate, bool functional)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void set_next_item_id(uint64_t id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { next_item_id_ = id; }
  uint32_t InternPredicate(const std::string& predicate) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

 private:
  CodeLayout layout_;
  std::vector<Node> nodes_ ABSL_GUARDED_BY(mu_);
  std::unordered_map<std::string, uint32_t> node_by_key_ ABSL_GUARDED_BY(mu_);
  std::vector<Item> items_ ABSL_GUARDED_BY(mu_);
  std::unordered_map<uint64_t, uint32_t> item_by_id_ ABSL_GUARDED_BY(mu_);
  std::vector<int8_t> codes_ ABSL_GUARDED_BY(mu_);       ///< one row per item slot
  std::vector<CodeParams> params_ ABSL_GUARDED_BY(mu_);  ///< one per item slot
  std::vector<std::string> predicates_ ABSL_GUARDED_BY(mu_);
  std::unordered_map<std::string, uint32_t> predicate_ids_ ABSL_GUARDED_BY(mu_);
  std::unordered_set<std::string> functional_ ABSL_GUARDED_BY(mu_);
  uint64_t live_items_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t next_item_id_ ABSL_GUARDED_BY(mu_) = 1;
};

/// The agent's semantic graph.
inline SemanticGraph& GraphOf(const AgentState& agent) {
  return static_cast<SemanticGraph&>(*agent.semantic);
}

/// The graph's view of a stored item, between the given node slots and interned predicate.
SemanticGraph::Item ToGraphItem(const ella::memory::storage::KnowledgeItemRecord& record,
                                uint64_t id, uint32_t subject, uint32_t object, uint32_t predicate);

/// Which items a query considers, translated to the graph's ids.
struct CompiledKnowledgeFilter {
  std::vector<std::string> node_types;
  std::vector<uint32_t> predicates;
  bool filter_predicates = false;
  std::vector<KnowledgeSource> sources;
  TimeMicros valid_at = 0;
  std::optional<TimeMicros> known_at;
  bool any_validity = false;
  bool matches_nothing = false;

  CompiledKnowledgeFilter(const SemanticGraph& graph, const KnowledgeFilter& filter, TimeMicros now)
      ABSL_SHARED_LOCKS_REQUIRED(graph.mutex());
  /// Whether the live item passes the filter.
  bool Matches(const SemanticGraph& graph, const SemanticGraph::Item& item) const
      ABSL_SHARED_LOCKS_REQUIRED(graph.mutex());
};

}  // namespace ella::engine
