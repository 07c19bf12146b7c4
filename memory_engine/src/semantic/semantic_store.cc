// SemanticStore: start-up loading and every write. Queries are in semantic_queries.cc.
#include "ella/engine/semantic/semantic_store.h"

#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/agent_state.h"
#include "core/key_codec.h"
#include "core/record_codec.h"
#include "core/rocks_storage.h"
#include "core/validation.h"
#include "ella/base/status_macros.h"
#include "ella/engine/core/agent_registry.h"
#include "ella/engine/core/text_embedder.h"
#include "semantic/item_text.h"
#include "semantic/name_key.h"
#include "semantic/seed_import.h"
#include "semantic/semantic_codec.h"
#include "semantic/semantic_support.h"
#include "semantic/semantic_writer.h"

namespace ella::engine {
namespace {

using ella::memory::storage::KnowledgeItemRecord;
using ella::memory::storage::NodeRecord;

absl::Status ValidateNode(const SemanticNode& node, const EmbeddingSpec& spec,
                          const EngineLimits& limits, absl::string_view field) {
  const auto sub = [&](absl::string_view name) { return absl::StrCat(field, ".", name); };
  if (absl::StatusOr<std::string> key = KeyOf(node.name, limits, sub("name")); !key.ok()) {
    return key.status();
  }
  RETURN_IF_ERROR(ValidateString(node.type, limits.max_short_string_bytes, sub("type")));
  RETURN_IF_ERROR(ValidateString(node.description, limits.max_text_bytes, sub("description")));
  RETURN_IF_ERROR(ValidateStringMap(node.attributes, limits, sub("attributes")));
  RETURN_IF_ERROR(ValidateLocation(node.location, sub("location")));
  if (node.first_seen && node.last_seen && *node.first_seen > *node.last_seen) {
    return absl::InvalidArgumentError(absl::StrCat(sub("last_seen"), ": before first_seen"));
  }
  return ValidateEmbedding(node.text_embedding, spec.text_dim, sub("text_embedding"));
}

/// "lives_at" -> "lives at".
/// Validates an item, fills in its defaults and embeds and encodes it.
absl::StatusOr<PreparedItem> PrepareItem(KnowledgeItem item, const EmbeddingSpec& spec,
                                         const CodeLayout& layout, const EngineLimits& limits,
                                         absl::string_view field) {
  const auto sub = [&](absl::string_view name) { return absl::StrCat(field, ".", name); };
  PreparedItem prepared;
  if (item.item_id != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(sub("item_id"), ": assigned by the server; leave it unset"));
  }
  ASSIGN_OR_RETURN(std::string subject, KeyOf(item.subject, limits, sub("subject")));
  prepared.subject_key = std::move(subject);
  if (item.predicate.empty()) return absl::InvalidArgumentError(sub("predicate") + ": required");
  RETURN_IF_ERROR(ValidateString(item.predicate, limits.max_short_string_bytes, sub("predicate")));
  if (item.object.empty() == item.object_literal.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        sub("object"), item.object.empty() ? ": give object (a node name) or object_literal"
                                           : ": give object or object_literal, not both"));
  }
  if (!item.object.empty()) {
    ASSIGN_OR_RETURN(std::string object, KeyOf(item.object, limits, sub("object")));
    prepared.object_key = std::move(object);
  }
  RETURN_IF_ERROR(
      ValidateString(item.object_literal, limits.max_text_bytes, sub("object_literal")));
  RETURN_IF_ERROR(ValidateString(item.text, limits.max_text_bytes, sub("text")));
  if (item.text.empty()) {
    item.text = DerivedItemText(item.subject, item.predicate,
                                item.object.empty() ? item.object_literal : item.object);
  }
  const auto source = static_cast<int32_t>(item.source);
  if (source < 0 || source > 3) {
    return absl::InvalidArgumentError(absl::StrCat(sub("source"), ": unknown value ", source));
  }
  if (item.source == KnowledgeSource::kUnspecified) item.source = KnowledgeSource::kObservation;
  if (!item.learned_at && !item.valid_from) {
    return absl::InvalidArgumentError(
        absl::StrCat(sub("valid_from"), ": required (or learned_at), in simulation time"));
  }
  if (!item.learned_at) item.learned_at = item.valid_from;
  if (!item.valid_from) item.valid_from = item.learned_at;
  if (item.valid_to && *item.valid_to <= *item.valid_from) {
    return absl::InvalidArgumentError(
        absl::StrCat(sub("valid_to"), ": must be after valid_from (the interval is [from, to))"));
  }
  if (!std::isfinite(item.confidence) || item.confidence < 0.0f || item.confidence > 1.0f) {
    return absl::InvalidArgumentError(absl::StrCat(sub("confidence"), ": must be in (0, 1]"));
  }
  if (item.confidence == 0.0f) item.confidence = 1.0f;
  RETURN_IF_ERROR(ValidateEmbedding(item.text_embedding, spec.text_dim, sub("text_embedding")));
  if (item.text_embedding.empty()) {
    if (spec.text_model != kBuiltinTextModel) {
      return absl::InvalidArgumentError(absl::StrCat(sub("text_embedding"),
                                                     ": required, the agent's text model \"",
                                                     spec.text_model, "\" is not built in"));
    }
    item.text_embedding = HashedTextEmbedder(spec.text_dim).Embed(item.text);
    if (item.text_embedding.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(sub("text"), ": has no words to embed"));
    }
  }
  item.superseded_by = 0;
  item.superseded_at.reset();
  prepared.codes.assign(layout.code_bytes(), 0);
  prepared.params = EncodeVector(layout, item.text_embedding, prepared.codes.data());
  prepared.item = std::move(item);
  return prepared;
}

absl::Status CheckBatch(size_t count, const EngineLimits& limits, absl::string_view field) {
  if (count > limits.max_knowledge_per_batch) {
    return absl::ResourceExhaustedError(absl::StrCat(
        field, ": ", count, " entries exceed the limit of ", limits.max_knowledge_per_batch));
  }
  return absl::OkStatus();
}

/// Checks the quota, commits and accounts for the bytes.
absl::Status CommitWithin(SemanticWriter& writer, AgentState& agent, const EngineLimits& limits,
                          absl::string_view field) ABSL_EXCLUSIVE_LOCKS_REQUIRED(agent.mu) {
  const int64_t delta = writer.BytesDelta();
  RETURN_IF_ERROR(CheckByteQuota(agent, limits.max_bytes_per_agent, delta, field));
  RETURN_IF_ERROR(writer.Commit());
  agent.semantic_bytes = static_cast<uint64_t>(
      std::max<int64_t>(0, static_cast<int64_t>(agent.semantic_bytes) + delta));
  return absl::OkStatus();
}

/// Stages a change on a writer under the agent's locks, checks the quota and commits; `done`
/// then reads what it needs while the locks are still held.
template <typename Stage, typename Done>
absl::Status WriteLocked(RocksStorage* storage, AgentState& agent, absl::string_view agent_id,
                         const EngineLimits& limits, absl::string_view field, Stage stage,
                         Done done) {
  absl::MutexLock agent_lock(&agent.mu);
  if (agent.deleted) return AgentNotFound(agent_id);
  SemanticGraph& graph = GraphOf(agent);
  absl::WriterMutexLock lock(&graph.mutex());
  SemanticWriter writer(storage, &graph, agent.internal_id, &agent.embedding);
  RETURN_IF_ERROR(stage(writer));
  RETURN_IF_ERROR(CommitWithin(writer, agent, limits, field));
  done(writer, graph);
  return absl::OkStatus();
}

/// Iterates one tag's records of an agent.
template <typename Fn>
absl::Status ForEachRecord(RocksStorage* storage, uint32_t agent, char tag, Fn fn) {
  return ForEachInRange(*storage, Family::kSemantic, semantic_keys::TagBegin(agent, tag),
                        semantic_keys::TagEnd(agent, tag), "loading semantic memory", fn);
}

}  // namespace

SemanticStore::SemanticStore(RocksStorage* storage, const AgentRegistry* registry,
                             const EngineLimits* limits, SearchPool* pool,
                             const EpisodicStore* episodic)
    : storage_(storage), registry_(registry), limits_(limits), pool_(pool), episodic_(episodic) {}

SemanticStore::~SemanticStore() = default;

std::unique_ptr<FamilyState> SemanticStore::NewAgentState(const EmbeddingSpec& embedding) {
  return std::make_unique<SemanticGraph>(embedding.text_dim);
}

absl::Status SemanticStore::LoadGraphs() {
  for (const std::shared_ptr<AgentState>& state : registry_->States()) {
    RETURN_IF_ERROR(LoadGraph(*state));
  }
  return absl::OkStatus();
}

absl::Status SemanticStore::LoadGraph(AgentState& state) {
  SemanticGraph& graph = GraphOf(state);
  absl::MutexLock agent_lock(&state.mu);
  absl::WriterMutexLock lock(&graph.mutex());
  const uint32_t agent = state.internal_id;
  uint64_t bytes = 0;
  RETURN_IF_ERROR(ForEachRecord(
      storage_, agent, semantic_keys::kNode,
      [&](std::string_view key, const rocksdb::Slice& value) {
        graph.mutex().AssertHeld();  // this loop runs under the lock taken above
        NodeRecord r;
        if (!r.ParseFromArray(value.data(), static_cast<int>(value.size()))) {
          return absl::DataLossError("malformed node record");
        }
        graph.SetNodeBytes(graph.AddNode(std::string(key), r.name(), r.type()), value.size());
        bytes += value.size();
        return absl::OkStatus();
      }));
  RETURN_IF_ERROR(
      ForEachRecord(storage_, agent, semantic_keys::kPredicate,
                    [&](std::string_view name, const rocksdb::Slice& value) {
                      graph.mutex().AssertHeld();
                      ella::memory::storage::PredicateRecord r;
                      if (!r.ParseFromArray(value.data(), static_cast<int>(value.size()))) {
                        return absl::DataLossError("malformed predicate record");
                      }
                      graph.SetFunctional(std::string(name), r.functional());
                      return absl::OkStatus();
                    }));
  std::vector<int8_t> codes(graph.layout().code_bytes());
  std::vector<float> embedding;
  RETURN_IF_ERROR(ForEachRecord(
      storage_, agent, semantic_keys::kItem,
      [&](std::string_view id_bytes, const rocksdb::Slice& value) {
        graph.mutex().AssertHeld();
        KnowledgeItemRecord r;
        if (id_bytes.size() != 8 ||
            !r.ParseFromArray(value.data(), static_cast<int>(value.size())) ||
            !DecodeVector(r.text_embedding(), embedding) ||
            embedding.size() != graph.layout().dim) {
          return absl::DataLossError("malformed knowledge item record");
        }
        const uint32_t subject = graph.FindNode(r.subject_key());
        const uint32_t object =
            r.object_key().empty() ? SemanticGraph::kNone : graph.FindNode(r.object_key());
        if (subject == SemanticGraph::kNone ||
            (!r.object_key().empty() && object == SemanticGraph::kNone)) {
          return absl::DataLossError("knowledge item names a node that is not stored");
        }
        const CodeParams params = EncodeVector(graph.layout(), embedding, codes.data());
        bytes += value.size();
        graph.AddItem(ToGraphItem(r, keys::ReadBigEndian64(id_bytes), subject, object,
                                  graph.InternPredicate(r.predicate())),
                      params, codes.data());
        return absl::OkStatus();
      }));
  ASSIGN_OR_RETURN(std::optional<std::string> meta,
                   storage_->Get(Family::kSemantic, semantic_keys::Meta(agent)));
  ella::memory::storage::SemanticMetaRecord m;
  if (meta && m.ParseFromString(*meta)) {
    graph.set_next_item_id(std::max(graph.next_item_id(), m.next_item_id()));
  }
  state.semantic_bytes = bytes;
  return absl::OkStatus();
}

absl::StatusOr<std::pair<std::vector<SemanticNode>, uint32_t>> SemanticStore::UpsertNodes(
    absl::string_view agent_id, std::vector<SemanticNode> nodes) {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  AgentState& agent = *found;
  RETURN_IF_ERROR(CheckBatch(nodes.size(), *limits_, "nodes"));
  for (size_t i = 0; i < nodes.size(); ++i) {
    RETURN_IF_ERROR(
        ValidateNode(nodes[i], agent.embedding, *limits_, absl::StrCat("nodes[", i, "]")));
  }
  std::vector<std::string> keys;
  std::vector<SemanticNode> stored;
  uint32_t created = 0;
  RETURN_IF_ERROR(WriteLocked(
      storage_, agent, agent_id, *limits_, "nodes",
      [&](SemanticWriter& writer) {
        for (SemanticNode& node : nodes) {
          keys.push_back(NameKey(node.name));
          bool is_new = false;
          RETURN_IF_ERROR(writer.UpsertNode(std::move(node), is_new));
        }
        return absl::OkStatus();
      },
      [&](const SemanticWriter& writer, const SemanticGraph& graph) {
        graph.mutex().AssertReaderHeld();  // WriteLocked holds it
        for (const std::string& key : keys) {
          stored.push_back(writer.staged_node(key));
          stored.back().item_count = graph.node(graph.FindNode(key)).live_items;
        }
        created = writer.created_nodes();
      }));
  return std::make_pair(std::move(stored), created);
}

absl::StatusOr<uint64_t> SemanticStore::DeleteNode(absl::string_view agent_id,
                                                   absl::string_view name) {
  ASSIGN_OR_RETURN(std::string key, KeyOf(name, *limits_, "name"));
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  AgentState& agent = *found;
  absl::MutexLock agent_lock(&agent.mu);
  if (agent.deleted) return AgentNotFound(agent_id);
  SemanticGraph& graph = GraphOf(agent);
  absl::WriterMutexLock lock(&graph.mutex());
  const uint32_t slot = graph.FindNode(key);
  if (slot == SemanticGraph::kNone) {
    return absl::NotFoundError(absl::StrCat("name: no node named \"", name, "\""));
  }
  rocksdb::WriteBatch batch;
  rocksdb::ColumnFamilyHandle* family = storage_->handle(Family::kSemantic);
  batch.Delete(family, semantic_keys::Node(agent.internal_id, key));
  std::vector<uint32_t> items;
  for (uint32_t item : graph.node(slot).items) {
    if (!graph.item(item).live) continue;
    items.push_back(item);
    batch.Delete(family, semantic_keys::Item(agent.internal_id, graph.item(item).id));
  }
  RETURN_IF_ERROR(storage_->Write(batch));
  uint64_t freed = graph.node(slot).record_bytes;
  for (uint32_t item : items) {
    freed += graph.item(item).record_bytes;
    graph.RemoveItem(item);
  }
  graph.RemoveNode(slot);
  agent.semantic_bytes -= std::min(agent.semantic_bytes, freed);
  return items.size();
}

absl::StatusOr<std::vector<PredicateSpec>> SemanticStore::DeclarePredicates(
    absl::string_view agent_id, const std::vector<PredicateSpec>& predicates) {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  AgentState& agent = *found;
  RETURN_IF_ERROR(CheckBatch(predicates.size(), *limits_, "predicates"));
  for (size_t i = 0; i < predicates.size(); ++i) {
    const std::string field = absl::StrCat("predicates[", i, "].name");
    if (predicates[i].name.empty()) return absl::InvalidArgumentError(field + ": required");
    RETURN_IF_ERROR(ValidateString(predicates[i].name, limits_->max_short_string_bytes, field));
  }
  RETURN_IF_ERROR(WriteLocked(
      storage_, agent, agent_id, *limits_, "predicates",
      [&](SemanticWriter& writer) {
        for (const PredicateSpec& p : predicates) writer.DeclarePredicate(p);
        return absl::OkStatus();
      },
      [](const SemanticWriter&, const SemanticGraph&) {}));
  std::vector<PredicateSpec> declared;
  absl::Status s =
      ForEachRecord(storage_, agent.internal_id, semantic_keys::kPredicate,
                    [&](std::string_view name, const rocksdb::Slice& value) {
                      ella::memory::storage::PredicateRecord r;
                      (void)r.ParseFromArray(value.data(), static_cast<int>(value.size()));
                      declared.push_back({std::string(name), r.functional()});
                      return absl::OkStatus();
                    });
  if (!s.ok()) return s;
  return declared;
}

absl::StatusOr<AddKnowledgeResult> SemanticStore::AddKnowledge(absl::string_view agent_id,
                                                               std::vector<KnowledgeItem> items,
                                                               bool create_missing_nodes) {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  AgentState& agent = *found;
  RETURN_IF_ERROR(CheckBatch(items.size(), *limits_, "items"));
  std::vector<PreparedItem> prepared;
  prepared.reserve(items.size());
  for (size_t i = 0; i < items.size(); ++i) {
    ASSIGN_OR_RETURN(PreparedItem p,
                     PrepareItem(std::move(items[i]), agent.embedding, GraphOf(agent).layout(),
                                 *limits_, absl::StrCat("items[", i, "]")));
    prepared.push_back(std::move(p));
  }
  AddKnowledgeResult result;
  RETURN_IF_ERROR(WriteLocked(
      storage_, agent, agent_id, *limits_, "items",
      [&](SemanticWriter& writer) {
        for (size_t i = 0; i < prepared.size(); ++i) {
          RETURN_IF_ERROR(writer.AddItem(std::move(prepared[i]), create_missing_nodes,
                                         absl::StrCat("items[", i, "]")));
        }
        return absl::OkStatus();
      },
      [&](const SemanticWriter& writer, const SemanticGraph&) {
        result = {writer.item_ids(), writer.closed_item_ids(), writer.created_nodes(),
                  writer.unchanged_items()};
      }));
  return result;
}

absl::StatusOr<SeedImportResult> SemanticStore::ImportSeed(absl::string_view agent_id,
                                                           absl::string_view json,
                                                           TimeMicros time) {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  AgentState& agent = *found;
  if (json.size() > limits_->max_seed_bytes) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "json: ", json.size(), " bytes exceed the limit of ", limits_->max_seed_bytes));
  }
  ASSIGN_OR_RETURN(SeedPlan plan, PlanSeedImport(json, time));
  for (const auto& [node, path] : plan.nodes) {
    RETURN_IF_ERROR(ValidateNode(node, agent.embedding, *limits_, path));
  }
  std::vector<PreparedItem> prepared;
  for (auto& [item, path] : plan.items) {
    ASSIGN_OR_RETURN(PreparedItem p, PrepareItem(std::move(item), agent.embedding,
                                                 GraphOf(agent).layout(), *limits_, path));
    prepared.push_back(std::move(p));
  }
  std::set<std::string> node_keys;
  SeedImportResult result;
  RETURN_IF_ERROR(WriteLocked(
      storage_, agent, agent_id, *limits_, "json",
      [&](SemanticWriter& writer) {
        for (const PredicateSpec& p : plan.predicates) writer.DeclarePredicate(p);
        for (auto& [node, path] : plan.nodes) {
          node_keys.insert(NameKey(node.name));
          bool created = false;
          RETURN_IF_ERROR(writer.UpsertNode(std::move(node), created));
        }
        for (size_t i = 0; i < prepared.size(); ++i) {
          RETURN_IF_ERROR(writer.AddItem(std::move(prepared[i]), true, plan.items[i].second));
        }
        return absl::OkStatus();
      },
      [&](const SemanticWriter& writer, const SemanticGraph&) {
        result.unchanged_items = writer.unchanged_items();
        result.items = static_cast<uint32_t>(writer.item_ids().size()) - result.unchanged_items;
      }));
  result.nodes = static_cast<uint32_t>(node_keys.size());
  return result;
}

}  // namespace ella::engine
