#include "semantic/semantic_codec.h"

#include "core/key_codec.h"
#include "core/record_codec.h"

namespace ella::engine {

using ella::memory::storage::KnowledgeItemRecord;
using ella::memory::storage::NodeRecord;

namespace semantic_keys {

std::string TagBegin(uint32_t agent, char tag) {
  std::string key = keys::AgentPrefix(agent);
  key.push_back(tag);
  return key;
}

std::string TagEnd(uint32_t agent, char tag) {
  std::string key = keys::AgentPrefix(agent);
  key.push_back(static_cast<char>(tag + 1));
  return key;
}

std::string Meta(uint32_t agent) { return TagBegin(agent, kMeta); }

std::string Node(uint32_t agent, std::string_view node_key) {
  return TagBegin(agent, kNode).append(node_key);
}

std::string Item(uint32_t agent, uint64_t item_id) {
  std::string key = TagBegin(agent, kItem);
  keys::AppendBigEndian64(item_id, key);
  return key;
}

std::string Predicate(uint32_t agent, std::string_view predicate) {
  return TagBegin(agent, kPredicate).append(predicate);
}

}  // namespace semantic_keys

NodeRecord ToNodeRecord(const SemanticNode& node) {
  NodeRecord r;
  r.set_name(node.name);
  r.set_type(node.type);
  r.set_description(node.description);
  r.mutable_attributes()->insert(node.attributes.begin(), node.attributes.end());
  if (node.location) {
    r.set_has_location(true);
    r.set_x(node.location->x);
    r.set_y(node.location->y);
    r.set_z(node.location->z);
  }
  if (node.first_seen && node.last_seen) {
    r.set_has_seen(true);
    r.set_first_seen_us(*node.first_seen);
    r.set_last_seen_us(*node.last_seen);
  }
  r.set_text_embedding(EncodeVector(node.text_embedding));
  return r;
}

SemanticNode FromNodeRecord(const NodeRecord& r, std::string key) {
  SemanticNode node;
  node.name = r.name();
  node.key = std::move(key);
  node.type = r.type();
  node.description = r.description();
  node.attributes.insert(r.attributes().begin(), r.attributes().end());
  if (r.has_location()) node.location = Vec3{r.x(), r.y(), r.z()};
  if (r.has_seen()) {
    node.first_seen = r.first_seen_us();
    node.last_seen = r.last_seen_us();
  }
  (void)DecodeVector(r.text_embedding(), node.text_embedding);
  return node;
}

KnowledgeItemRecord ToItemRecord(const KnowledgeItem& item, const std::string& subject_key,
                                 const std::string& object_key) {
  KnowledgeItemRecord r;
  r.set_subject_key(subject_key);
  r.set_predicate(item.predicate);
  r.set_object_key(object_key);
  r.set_object_literal(item.object_literal);
  r.set_text(item.text);
  r.set_source(static_cast<int32_t>(item.source));
  r.set_source_event_id(item.source_event_id);
  r.set_learned_at_us(item.learned_at.value_or(0));
  r.set_valid_from_us(item.valid_from.value_or(0));
  if (item.valid_to) {
    r.set_has_valid_to(true);
    r.set_valid_to_us(*item.valid_to);
  }
  r.set_had_valid_to(r.has_valid_to());
  r.set_original_valid_to_us(r.valid_to_us());
  r.set_confidence(item.confidence);
  r.set_text_embedding(EncodeVector(item.text_embedding));
  return r;
}

KnowledgeItem FromItemRecord(const KnowledgeItemRecord& r, uint64_t item_id) {
  KnowledgeItem item;
  item.item_id = item_id;
  item.subject = r.subject_key();
  item.predicate = r.predicate();
  item.object = r.object_key();
  item.object_literal = r.object_literal();
  item.text = r.text();
  item.source = static_cast<KnowledgeSource>(r.source());
  item.source_event_id = r.source_event_id();
  item.learned_at = r.learned_at_us();
  item.valid_from = r.valid_from_us();
  if (r.has_valid_to()) item.valid_to = r.valid_to_us();
  item.confidence = r.confidence();
  (void)DecodeVector(r.text_embedding(), item.text_embedding);
  item.superseded_by = r.superseded_by();
  if (r.superseded_by() != 0) item.superseded_at = r.superseded_at_us();
  return item;
}

}  // namespace ella::engine
