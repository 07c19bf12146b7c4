#pragma once

// Helpers shared by the write and query halves of SemanticStore.
#include <rocksdb/db.h>

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/rocks_storage.h"
#include "ella/engine/core/limits.h"
#include "ella/engine/semantic/semantic_types.h"
#include "ella/memory/storage/records.pb.h"
#include "semantic/semantic_graph.h"

namespace ella::engine {

struct AgentState;

/// Reads one agent's semantic records from a single RocksDB snapshot (taken at construction:
/// construct it under the graph's lock so both agree).
class SemanticReader {
 public:
  SemanticReader(RocksStorage* storage, uint32_t agent);
  ~SemanticReader();
  SemanticReader(const SemanticReader&) = delete;
  SemanticReader& operator=(const SemanticReader&) = delete;

  /// The records of the items, in order; DATA_LOSS when one is missing.
  absl::StatusOr<std::vector<ella::memory::storage::KnowledgeItemRecord>> Items(
      std::span<const uint64_t> ids) const;
  absl::StatusOr<SemanticNode> Node(const std::string& key) const;
  const rocksdb::Snapshot* snapshot() const { return snapshot_; }

 private:
  RocksStorage* storage_;
  uint32_t agent_;
  const rocksdb::Snapshot* snapshot_;
};

/// The item in public form: subject and object as their nodes' display names.
KnowledgeItem PublicItem(const SemanticGraph& graph,
                         const ella::memory::storage::KnowledgeItemRecord& record, uint64_t id,
                         bool with_embedding) ABSL_SHARED_LOCKS_REQUIRED(graph.mutex());

absl::Status ValidateFilter(const KnowledgeFilter& filter, const EngineLimits& limits,
                            absl::string_view field);
absl::Status ValidateTopK(uint32_t top_k, const EngineLimits& limits);

/// The node's key for a name given by a client; INVALID_ARGUMENT when it has no letters or digits.
absl::StatusOr<std::string> KeyOf(absl::string_view name, const EngineLimits& limits,
                                  absl::string_view field);

/// The query embedding: given, or computed from text with the agent's model.
absl::StatusOr<std::vector<float>> QueryEmbedding(const EmbeddingSpec& spec, absl::string_view text,
                                                  std::vector<float> embedding,
                                                  const EngineLimits& limits);

}  // namespace ella::engine
