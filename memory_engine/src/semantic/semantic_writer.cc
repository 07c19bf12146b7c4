#include "semantic/semantic_writer.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "core/rocks_storage.h"
#include "ella/base/status_macros.h"
#include "ella/engine/core/text_embedder.h"
#include "semantic/name_key.h"
#include "semantic/semantic_codec.h"

namespace ella::engine {
namespace {

using ella::memory::storage::KnowledgeItemRecord;
using ella::memory::storage::NodeRecord;

/// What a node's embedding describes.
std::string NodeText(const SemanticNode& node) {
  return node.description.empty() ? node.name : absl::StrCat(node.name, ": ", node.description);
}

void CloseRecord(KnowledgeItemRecord& record, TimeMicros at, uint64_t by, TimeMicros learned) {
  record.set_has_valid_to(true);
  record.set_valid_to_us(at);
  record.set_superseded_by(by);
  record.set_superseded_at_us(learned);
}

uint64_t ReadNextItemId(const SemanticGraph& graph) {
  graph.mutex().AssertHeld();
  return graph.next_item_id();
}

}  // namespace

SemanticWriter::SemanticWriter(RocksStorage* storage, SemanticGraph* graph, uint32_t agent,
                               const EmbeddingSpec* embedding)
    : storage_(storage),
      graph_(graph),
      agent_(agent),
      embedding_(embedding),
      next_item_id_(ReadNextItemId(*graph)) {}

absl::Status SemanticWriter::UpsertNode(SemanticNode node, bool& created) {
  graph_->mutex().AssertHeld();
  const std::string key = NameKey(node.name);
  std::optional<SemanticNode> base;
  if (auto it = nodes_.find(key); it != nodes_.end()) {
    base = it->second.node;
  } else if (graph_->FindNode(key) != SemanticGraph::kNone) {
    ASSIGN_OR_RETURN(std::optional<std::string> value,
                     storage_->Get(Family::kSemantic, semantic_keys::Node(agent_, key)));
    NodeRecord record;
    if (!value || !record.ParseFromString(*value)) {
      return absl::DataLossError(
          absl::StrCat("node record of \"", key, "\" is missing or corrupt"));
    }
    base = FromNodeRecord(record, key);
  }
  const bool exists_in_graph = graph_->FindNode(key) != SemanticGraph::kNone;
  created = !base.has_value();
  node.key = key;
  if (base) {
    if (node.type.empty()) node.type = base->type;
    const bool text_changed = node.name != base->name ||
                              (!node.description.empty() && node.description != base->description);
    if (node.description.empty()) node.description = base->description;
    for (auto& [k, v] : base->attributes) node.attributes.emplace(k, v);  // given keys win
    if (!node.location) node.location = base->location;
    if (base->first_seen) {
      node.first_seen =
          node.first_seen ? std::min(*node.first_seen, *base->first_seen) : base->first_seen;
      node.last_seen =
          node.last_seen ? std::max(*node.last_seen, *base->last_seen) : base->last_seen;
    }
    if (node.text_embedding.empty() && !text_changed) node.text_embedding = base->text_embedding;
  } else {
    if (node.type.empty()) node.type = "other";
    ++created_nodes_;
  }
  if (node.first_seen && !node.last_seen) node.last_seen = node.first_seen;
  if (node.last_seen && !node.first_seen) node.first_seen = node.last_seen;
  if (node.text_embedding.empty() && embedding_->text_model == kBuiltinTextModel) {
    node.text_embedding = HashedTextEmbedder(embedding_->text_dim).Embed(NodeText(node));
  }
  nodes_[key] = StagedNode{std::move(node), exists_in_graph};
  return absl::OkStatus();
}

void SemanticWriter::DeclarePredicate(const PredicateSpec& predicate) {
  predicates_[predicate.name] = predicate.functional;
}

bool SemanticWriter::IsFunctional(const std::string& predicate) const {
  graph_->mutex().AssertHeld();
  if (auto it = predicates_.find(predicate); it != predicates_.end()) return it->second;
  return graph_->IsFunctional(predicate);
}

absl::Status SemanticWriter::EnsureNode(const std::string& key, const std::string& name,
                                        bool create, absl::string_view field) {
  graph_->mutex().AssertHeld();
  if (nodes_.count(key) > 0 || graph_->FindNode(key) != SemanticGraph::kNone) {
    return absl::OkStatus();
  }
  if (!create) {
    return absl::NotFoundError(absl::StrCat(field, ": no node named \"", name,
                                            "\" (create it first or set create_missing_nodes)"));
  }
  SemanticNode node;
  node.name = name;
  bool created = false;
  return UpsertNode(std::move(node), created);
}

std::vector<SemanticWriter::Value> SemanticWriter::ValuesOf(const std::string& subject_key,
                                                            const std::string& predicate) const {
  graph_->mutex().AssertHeld();
  std::vector<Value> values;
  const uint32_t subject = graph_->FindNode(subject_key);
  const uint32_t predicate_id = graph_->FindPredicate(predicate);
  if (subject != SemanticGraph::kNone && predicate_id != SemanticGraph::kNone) {
    for (uint32_t slot : graph_->node(subject).items) {
      const SemanticGraph::Item& item = graph_->item(slot);
      if (!item.live || item.subject != subject || item.predicate != predicate_id) continue;
      auto closed = closed_.find(item.id);
      const TimeMicros end = closed != closed_.end() ? closed->second.valid_to_us() : item.valid_to;
      values.push_back(Value{item.id, item.valid_from, end});
    }
  }
  for (size_t i = 0; i < items_.size(); ++i) {
    const KnowledgeItemRecord& r = item_records_[i];
    if (r.subject_key() != subject_key || r.predicate() != predicate) continue;
    values.push_back(
        Value{staged_ids_[i], r.valid_from_us(), r.has_valid_to() ? r.valid_to_us() : kOpenEnd});
  }
  return values;
}

absl::StatusOr<std::optional<uint64_t>> SemanticWriter::SameFact(const PreparedItem& prepared) {
  graph_->mutex().AssertHeld();
  const KnowledgeItem& item = prepared.item;
  const TimeMicros from = *item.valid_from;
  const TimeMicros to = item.valid_to ? *item.valid_to : kOpenEnd;
  const auto overlaps = [&](TimeMicros other_from, TimeMicros other_to) {
    return other_from < to && from < other_to;
  };
  for (size_t i = 0; i < items_.size(); ++i) {
    const KnowledgeItemRecord& r = item_records_[i];
    if (r.subject_key() == prepared.subject_key && r.predicate() == item.predicate &&
        r.object_key() == prepared.object_key && r.object_literal() == item.object_literal &&
        overlaps(r.valid_from_us(), r.has_valid_to() ? r.valid_to_us() : kOpenEnd)) {
      return staged_ids_[i];
    }
  }
  const uint32_t subject = graph_->FindNode(prepared.subject_key);
  const uint32_t predicate = graph_->FindPredicate(item.predicate);
  if (subject == SemanticGraph::kNone || predicate == SemanticGraph::kNone) return std::nullopt;
  const uint32_t object =
      prepared.object_key.empty() ? SemanticGraph::kNone : graph_->FindNode(prepared.object_key);
  if (!prepared.object_key.empty() && object == SemanticGraph::kNone) return std::nullopt;
  for (uint32_t slot : graph_->node(subject).items) {
    const SemanticGraph::Item& known = graph_->item(slot);
    if (!known.live || known.subject != subject || known.predicate != predicate ||
        known.object != object) {
      continue;
    }
    auto closed = closed_.find(known.id);
    const TimeMicros end = closed != closed_.end() ? closed->second.valid_to_us() : known.valid_to;
    if (!overlaps(known.valid_from, end)) continue;
    if (object != SemanticGraph::kNone) return known.id;
    // The graph keeps a literal's first kLiteralBytes only; longer ones are compared in full.
    if (known.literal != item.object_literal.substr(0, SemanticGraph::kLiteralBytes)) continue;
    if (item.object_literal.size() < SemanticGraph::kLiteralBytes) return known.id;
    ASSIGN_OR_RETURN(KnowledgeItemRecord record, ReadItemRecord(known.id));
    if (record.object_literal() == item.object_literal) return known.id;
  }
  return std::nullopt;
}

absl::StatusOr<KnowledgeItemRecord*> SemanticWriter::ClosableRecord(uint64_t id) {
  graph_->mutex().AssertHeld();
  for (size_t i = 0; i < staged_ids_.size(); ++i) {
    if (staged_ids_[i] == id) return &item_records_[i];
  }
  if (auto it = closed_.find(id); it != closed_.end()) return &it->second;
  ASSIGN_OR_RETURN(KnowledgeItemRecord record, ReadItemRecord(id));
  return &closed_.emplace(id, std::move(record)).first->second;
}

absl::StatusOr<KnowledgeItemRecord> SemanticWriter::ReadItemRecord(uint64_t id) const {
  ASSIGN_OR_RETURN(std::optional<std::string> value,
                   storage_->Get(Family::kSemantic, semantic_keys::Item(agent_, id)));
  KnowledgeItemRecord record;
  if (!value || !record.ParseFromString(*value)) {
    return absl::DataLossError(absl::StrCat("item record ", id, " is missing or corrupt"));
  }
  return record;
}

absl::Status SemanticWriter::AddItem(PreparedItem prepared, bool create_missing_nodes,
                                     absl::string_view field) {
  graph_->mutex().AssertHeld();
  const KnowledgeItem& item = prepared.item;
  RETURN_IF_ERROR(EnsureNode(prepared.subject_key, item.subject, create_missing_nodes,
                             absl::StrCat(field, ".subject")));
  if (!prepared.object_key.empty()) {
    RETURN_IF_ERROR(EnsureNode(prepared.object_key, item.object, create_missing_nodes,
                               absl::StrCat(field, ".object")));
  }
  ASSIGN_OR_RETURN(std::optional<uint64_t> known, SameFact(prepared));
  if (known.has_value()) {
    item_ids_.push_back(*known);
    ++unchanged_items_;
    return absl::OkStatus();
  }
  const uint64_t id = next_item_id_++;
  KnowledgeItemRecord record = ToItemRecord(item, prepared.subject_key, prepared.object_key);
  if (IsFunctional(item.predicate)) {
    // The succession of values ordered by valid_from: the value in force at the new one's start
    // ends there, and the new one ends where the next value starts.
    const TimeMicros from = *item.valid_from;
    std::optional<Value> before, after;
    for (const Value& v : ValuesOf(prepared.subject_key, item.predicate)) {
      if (v.valid_from <= from) {
        if (!before || v.valid_from > before->valid_from ||
            (v.valid_from == before->valid_from && v.id > before->id)) {
          before = v;
        }
      } else if (!after || v.valid_from < after->valid_from) {
        after = v;
      }
    }
    if (before && before->valid_to > from) {
      ASSIGN_OR_RETURN(KnowledgeItemRecord * old, ClosableRecord(before->id));
      CloseRecord(*old, from, id, *item.learned_at);
    }
    if (after && (!record.has_valid_to() || record.valid_to_us() > after->valid_from)) {
      CloseRecord(record, after->valid_from, after->id, *item.learned_at);
    }
  }
  item_ids_.push_back(id);
  staged_ids_.push_back(id);
  item_records_.push_back(std::move(record));
  items_.push_back(std::move(prepared));
  return absl::OkStatus();
}

std::vector<uint64_t> SemanticWriter::closed_item_ids() const {
  std::vector<uint64_t> ids;
  for (const auto& [id, record] : closed_) ids.push_back(id);
  for (size_t i = 0; i < item_records_.size(); ++i) {
    // Items of this batch closed by later ones of the same batch.
    if (item_records_[i].superseded_by() > staged_ids_[i]) ids.push_back(staged_ids_[i]);
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

int64_t SemanticWriter::BytesDelta() const {
  graph_->mutex().AssertHeld();
  int64_t delta = 0;
  for (const auto& [key, staged] : nodes_) {
    delta += static_cast<int64_t>(ToNodeRecord(staged.node).ByteSizeLong());
    const uint32_t slot = graph_->FindNode(key);
    if (slot != SemanticGraph::kNone)
      delta -= static_cast<int64_t>(graph_->node(slot).record_bytes);
  }
  for (const KnowledgeItemRecord& r : item_records_)
    delta += static_cast<int64_t>(r.ByteSizeLong());
  for (const auto& [id, record] : closed_) {
    delta += static_cast<int64_t>(record.ByteSizeLong());
    const uint32_t slot = graph_->FindItem(id);
    if (slot != SemanticGraph::kNone)
      delta -= static_cast<int64_t>(graph_->item(slot).record_bytes);
  }
  return delta;
}

absl::Status SemanticWriter::Commit() {
  graph_->mutex().AssertHeld();
  rocksdb::WriteBatch batch;
  rocksdb::ColumnFamilyHandle* family = storage_->handle(Family::kSemantic);
  std::map<std::string, uint64_t> node_bytes;
  for (const auto& [key, staged] : nodes_) {
    const std::string value = ToNodeRecord(staged.node).SerializeAsString();
    node_bytes[key] = value.size();
    batch.Put(family, semantic_keys::Node(agent_, key), value);
  }
  for (const auto& [name, functional] : predicates_) {
    ella::memory::storage::PredicateRecord record;
    record.set_functional(functional);
    batch.Put(family, semantic_keys::Predicate(agent_, name), record.SerializeAsString());
  }
  for (size_t i = 0; i < items_.size(); ++i) {
    batch.Put(family, semantic_keys::Item(agent_, staged_ids_[i]),
              item_records_[i].SerializeAsString());
  }
  for (const auto& [id, record] : closed_) {
    batch.Put(family, semantic_keys::Item(agent_, id), record.SerializeAsString());
  }
  if (!items_.empty()) {
    ella::memory::storage::SemanticMetaRecord meta;
    meta.set_next_item_id(next_item_id_);
    batch.Put(family, semantic_keys::Meta(agent_), meta.SerializeAsString());
  }
  RETURN_IF_ERROR(storage_->Write(batch));

  for (auto& [key, staged] : nodes_) {
    const uint32_t slot = graph_->FindNode(key);
    const uint32_t updated =
        slot != SemanticGraph::kNone
            ? (graph_->UpdateNode(slot, staged.node.name, staged.node.type), slot)
            : graph_->AddNode(key, staged.node.name, staged.node.type);
    graph_->SetNodeBytes(updated, node_bytes[key]);
  }
  for (const auto& [name, functional] : predicates_) graph_->SetFunctional(name, functional);
  for (size_t i = 0; i < items_.size(); ++i) {
    const KnowledgeItemRecord& r = item_records_[i];
    const uint32_t object =
        r.object_key().empty() ? SemanticGraph::kNone : graph_->FindNode(r.object_key());
    graph_->AddItem(ToGraphItem(r, staged_ids_[i], graph_->FindNode(r.subject_key()), object,
                                graph_->InternPredicate(r.predicate())),
                    items_[i].params, items_[i].codes.data());
  }
  for (const auto& [id, record] : closed_) {
    const uint32_t slot = graph_->FindItem(id);
    if (slot == SemanticGraph::kNone) continue;
    SemanticGraph::Item& item = graph_->mutable_item(slot);
    item = ToGraphItem(record, id, item.subject, item.object, item.predicate);
  }
  graph_->set_next_item_id(next_item_id_);
  return absl::OkStatus();
}

}  // namespace ella::engine
