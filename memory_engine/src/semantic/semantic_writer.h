#pragma once

#include <rocksdb/write_batch.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/engine/semantic/semantic_types.h"
#include "ella/memory/storage/records.pb.h"
#include "index/vector_code.h"
#include "semantic/semantic_graph.h"

namespace ella::engine {

class RocksStorage;

/// An item validated and embedded outside any lock, ready for SemanticWriter::AddItem.
struct PreparedItem {
  KnowledgeItem item;  ///< learned_at, valid_from set; confidence in (0, 1]
  std::string subject_key, object_key;
  CodeParams params;
  std::vector<int8_t> codes;
};

/// One atomic change to an agent's semantic memory: nodes, predicates and items staged against
/// the graph as it is plus what the batch staged before, then written as one WriteBatch and
/// applied to the graph. The caller holds the agent's mutex and the graph's mutex exclusively
/// from construction to Commit; the methods that read or change the graph assert it (the lock
/// analysis cannot see that the caller's graph is graph_).
class SemanticWriter {
 public:
  SemanticWriter(RocksStorage* storage, SemanticGraph* graph, uint32_t agent,
                 const EmbeddingSpec* embedding);

  /// Creates the node or merges it into the stored one (README "Semantic memory"). The node
  /// must be validated; `created` says whether it is new.
  absl::Status UpsertNode(SemanticNode node, bool& created);
  void DeclarePredicate(const PredicateSpec& predicate);
  /// Stages an item; unknown subject/object nodes are created (type "other") when
  /// create_missing_nodes, else NOT_FOUND naming `field`. An item that states a fact already
  /// known — same subject, predicate and object or literal, validity overlapping — is not
  /// staged: the known item's id stands for it, so repeating a write changes nothing.
  absl::Status AddItem(PreparedItem prepared, bool create_missing_nodes, absl::string_view field);

  /// How many bytes the staged records add to the agent's semantic records (negative when
  /// they shrink); serialises every staged record, so call it once, before Commit.
  int64_t BytesDelta() const;

  /// Writes everything staged and applies it to the graph.
  absl::Status Commit();

  /// Per AddItem call, in order: the new item's id, or the known item's that it repeated.
  const std::vector<uint64_t>& item_ids() const { return item_ids_; }
  /// AddItem calls that repeated a known fact.
  uint32_t unchanged_items() const { return unchanged_items_; }
  std::vector<uint64_t> closed_item_ids() const;
  uint32_t created_nodes() const { return created_nodes_; }
  /// The node as it will be stored (after UpsertNode).
  const SemanticNode& staged_node(const std::string& key) const { return nodes_.at(key).node; }

 private:
  struct StagedNode {
    SemanticNode node;
    bool exists = false;  ///< in the graph already
  };
  /// One item of (subject, predicate) as the supersession rule sees it.
  struct Value {
    uint64_t id;
    TimeMicros valid_from, valid_to;
  };
  absl::Status EnsureNode(const std::string& key, const std::string& name, bool create,
                          absl::string_view field);
  /// The stored or staged record of an existing item, for closing it.
  absl::StatusOr<ella::memory::storage::KnowledgeItemRecord*> ClosableRecord(uint64_t id);
  absl::StatusOr<ella::memory::storage::KnowledgeItemRecord> ReadItemRecord(uint64_t id) const;
  std::vector<Value> ValuesOf(const std::string& subject_key, const std::string& predicate) const;
  /// The id of a known or staged item stating the same fact with overlapping validity.
  absl::StatusOr<std::optional<uint64_t>> SameFact(const PreparedItem& prepared);
  bool IsFunctional(const std::string& predicate) const;

  RocksStorage* storage_;
  SemanticGraph* graph_;
  uint32_t agent_;
  const EmbeddingSpec* embedding_;
  std::map<std::string, StagedNode> nodes_;
  std::map<std::string, bool> predicates_;
  std::vector<PreparedItem> items_;
  std::vector<ella::memory::storage::KnowledgeItemRecord> item_records_;   ///< per items_ entry
  std::vector<uint64_t> staged_ids_;                                       ///< per items_ entry
  std::map<uint64_t, ella::memory::storage::KnowledgeItemRecord> closed_;  ///< existing items
  std::vector<uint64_t> item_ids_;
  uint64_t next_item_id_;
  uint32_t created_nodes_ = 0;
  uint32_t unchanged_items_ = 0;
};

}  // namespace ella::engine
