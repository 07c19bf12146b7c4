#include "semantic/semantic_support.h"

#include <chrono>

#include "absl/strings/str_cat.h"
#include "core/validation.h"
#include "ella/base/status_macros.h"
#include "ella/engine/core/text_embedder.h"
#include "semantic/name_key.h"
#include "semantic/semantic_codec.h"

namespace ella::engine {

using ella::memory::storage::KnowledgeItemRecord;

SemanticReader::SemanticReader(RocksStorage* storage, uint32_t agent)
    : storage_(storage), agent_(agent), snapshot_(storage->db()->GetSnapshot()) {}

SemanticReader::~SemanticReader() { storage_->db()->ReleaseSnapshot(snapshot_); }

absl::StatusOr<std::vector<KnowledgeItemRecord>> SemanticReader::Items(
    std::span<const uint64_t> ids) const {
  std::vector<std::string> keys;
  keys.reserve(ids.size());
  for (uint64_t id : ids) keys.push_back(semantic_keys::Item(agent_, id));
  std::vector<rocksdb::Slice> slices(keys.begin(), keys.end());
  std::vector<rocksdb::PinnableSlice> values(keys.size());
  std::vector<rocksdb::Status> statuses(keys.size());
  rocksdb::ReadOptions options;
  options.snapshot = snapshot_;
  storage_->db()->MultiGet(options, storage_->handle(Family::kSemantic), keys.size(), slices.data(),
                           values.data(), statuses.data());
  std::vector<KnowledgeItemRecord> records(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    if (!statuses[i].ok() ||
        !records[i].ParseFromArray(values[i].data(), static_cast<int>(values[i].size()))) {
      return absl::DataLossError(
          absl::StrCat("item record ", ids[i], " is missing or corrupt: ", statuses[i].ToString()));
    }
  }
  return records;
}

absl::StatusOr<SemanticNode> SemanticReader::Node(const std::string& key) const {
  ASSIGN_OR_RETURN(std::optional<std::string> value,
                   storage_->Get(Family::kSemantic, semantic_keys::Node(agent_, key), snapshot_));
  ella::memory::storage::NodeRecord record;
  if (!value || !record.ParseFromString(*value)) {
    return absl::DataLossError(absl::StrCat("node record of \"", key, "\" is missing or corrupt"));
  }
  return FromNodeRecord(record, key);
}

KnowledgeItem PublicItem(const SemanticGraph& graph, const KnowledgeItemRecord& record, uint64_t id,
                         bool with_embedding) ABSL_SHARED_LOCKS_REQUIRED(graph.mutex()) {
  KnowledgeItem item = FromItemRecord(record, id);
  const auto display = [&](const std::string& key) {
    graph.mutex().AssertReaderHeld();
    const uint32_t slot = graph.FindNode(key);
    return slot == SemanticGraph::kNone ? key : graph.node(slot).name;
  };
  item.subject = display(record.subject_key());
  if (!record.object_key().empty()) item.object = display(record.object_key());
  if (!with_embedding) item.text_embedding.clear();
  return item;
}

absl::Status ValidateFilter(const KnowledgeFilter& filter, const EngineLimits& limits,
                            absl::string_view field) {
  RETURN_IF_ERROR(
      ValidateStringList(filter.node_types, limits, absl::StrCat(field, ".node_types")));
  RETURN_IF_ERROR(
      ValidateStringList(filter.predicates, limits, absl::StrCat(field, ".predicates")));
  if (filter.sources.size() > limits.max_list_entries) {
    return absl::ResourceExhaustedError(
        absl::StrCat(field, ".sources: more than ", limits.max_list_entries, " entries"));
  }
  for (KnowledgeSource s : filter.sources) {
    if (static_cast<int32_t>(s) < 0 || static_cast<int32_t>(s) > 3) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".sources: unknown source"));
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateTopK(uint32_t top_k, const EngineLimits& limits) {
  if (top_k == 0) return absl::InvalidArgumentError("top_k: must be at least 1");
  if (top_k > limits.max_top_k) {
    return absl::ResourceExhaustedError(
        absl::StrCat("top_k: ", top_k, " exceeds the limit of ", limits.max_top_k));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> KeyOf(absl::string_view name, const EngineLimits& limits,
                                  absl::string_view field) {
  RETURN_IF_ERROR(ValidateString(name, limits.max_short_string_bytes, field));
  std::string key = NameKey(name);
  if (key.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": a name needs at least one letter or digit"));
  }
  return key;
}

absl::StatusOr<std::vector<float>> QueryEmbedding(const EmbeddingSpec& spec, absl::string_view text,
                                                  std::vector<float> embedding,
                                                  const EngineLimits& limits) {
  RETURN_IF_ERROR(ValidateString(text, limits.max_text_bytes, "text"));
  RETURN_IF_ERROR(ValidateEmbedding(embedding, spec.text_dim, "text_embedding"));
  if (!embedding.empty() && !text.empty()) {
    return absl::InvalidArgumentError("text_embedding: give text or text_embedding, not both");
  }
  if (!embedding.empty()) return embedding;
  if (text.empty()) return absl::InvalidArgumentError("text: required (or text_embedding)");
  if (spec.text_model != kBuiltinTextModel) {
    return absl::InvalidArgumentError(
        absl::StrCat("text_embedding: required, the agent's text "
                     "model \"",
                     spec.text_model, "\" is not built in"));
  }
  return HashedTextEmbedder(spec.text_dim).Embed(text);
}

}  // namespace ella::engine
