#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/engine/core/limits.h"
#include "ella/engine/semantic/semantic_types.h"

namespace ella::engine {

class AgentRegistry;
class EpisodicStore;
class FamilyState;
class RocksStorage;
class SearchPool;
struct AgentState;

/// Name-centric semantic memory (paper section 4.1): per agent, nodes keyed by normalised name
/// and knowledge items linking them, stored in RocksDB's semantic family with an in-memory graph
/// and int8 codes of the item embeddings for search. Writes are one WriteBatch each.
class SemanticStore {
 public:
  /// `pool` (may be null) lends large scans helper threads; `episodic` answers EventsNaming.
  SemanticStore(RocksStorage* storage, const AgentRegistry* registry, const EngineLimits* limits,
                SearchPool* pool, const EpisodicStore* episodic);
  ~SemanticStore();

  /// A new agent's empty semantic graph (AgentRegistry's factory for this family).
  static std::unique_ptr<FamilyState> NewAgentState(const EmbeddingSpec& embedding);

  /// Builds every agent's graph from RocksDB (at start-up, before serving).
  absl::Status LoadGraphs();
  /// Builds one agent's graph from RocksDB (LoadGraphs, and an agent being imported).
  absl::Status LoadGraph(AgentState& state);

  /// Creates or updates nodes, all or none. Returns them as stored and how many were new.
  absl::StatusOr<std::pair<std::vector<SemanticNode>, uint32_t>> UpsertNodes(
      absl::string_view agent_id, std::vector<SemanticNode> nodes);
  absl::StatusOr<SemanticNode> GetNode(absl::string_view agent_id, absl::string_view name) const;
  /// Every item with the node as subject or object, by id.
  absl::StatusOr<std::vector<KnowledgeItem>> NodeItems(absl::string_view agent_id,
                                                       absl::string_view name) const;
  /// Ids of the agent's episodic events whose names include the node's name, newest first.
  absl::StatusOr<std::vector<uint64_t>> EventsNaming(absl::string_view agent_id,
                                                     absl::string_view name,
                                                     size_t max_events) const;
  /// Nodes in key order after `page_token`, at most page_size.
  absl::StatusOr<NodePage> ListNodes(absl::string_view agent_id,
                                     const std::vector<std::string>& types, uint32_t page_size,
                                     absl::string_view page_token) const;
  /// Deletes the node and its items; returns how many items went.
  absl::StatusOr<uint64_t> DeleteNode(absl::string_view agent_id, absl::string_view name);

  /// Declares predicates; returns every declared predicate, by name.
  absl::StatusOr<std::vector<PredicateSpec>> DeclarePredicates(
      absl::string_view agent_id, const std::vector<PredicateSpec>& predicates);

  /// Validates the batch, embeds what lacks embeddings and stores it atomically; an item with a
  /// functional predicate closes the subject's value valid before it (valid_to = its
  /// valid_from) and is itself closed by a value that starts later.
  absl::StatusOr<AddKnowledgeResult> AddKnowledge(absl::string_view agent_id,
                                                  std::vector<KnowledgeItem> items,
                                                  bool create_missing_nodes);

  /// The exact top-k items by cosine with the query.
  absl::StatusOr<KnowledgeResult> Query(absl::string_view agent_id,
                                        const KnowledgeQuery& query) const;
  /// The same ranking by brute force over the stored vectors: the reference for tests.
  absl::StatusOr<KnowledgeResult> QueryReference(absl::string_view agent_id,
                                                 const KnowledgeQuery& query) const;
  /// Breadth-first neighbourhood of a node.
  absl::StatusOr<NeighborsResult> Neighbors(absl::string_view agent_id,
                                            const NeighborsQuery& query) const;
  /// Personalised PageRank from the query's names combined with similarity (README).
  absl::StatusOr<MultiHopResult> MultiHop(absl::string_view agent_id,
                                          const MultiHopQuery& query) const;
  /// The succession of values of (subject, predicate).
  absl::StatusOr<std::vector<KnowledgeItem>> History(absl::string_view agent_id,
                                                     absl::string_view subject,
                                                     absl::string_view predicate) const;

  /// Imports a seed knowledge JSON document (README "Seed knowledge") as one batch.
  /// Importing the same document again adds nothing (writes are idempotent).
  absl::StatusOr<SeedImportResult> ImportSeed(absl::string_view agent_id, absl::string_view json,
                                              TimeMicros time);

 private:
  absl::StatusOr<KnowledgeResult> RankByCosine(absl::string_view agent_id,
                                               const KnowledgeQuery& query, bool brute_force) const;

  RocksStorage* storage_;
  const AgentRegistry* registry_;
  const EngineLimits* limits_;
  SearchPool* pool_;
  const EpisodicStore* episodic_;
};

}  // namespace ella::engine
