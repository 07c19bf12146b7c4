#include "semantic/semantic_graph.h"

#include <algorithm>
#include <cstring>

namespace ella::engine {

uint32_t SemanticGraph::FindNode(absl::string_view key) const {
  auto it = node_by_key_.find(std::string(key));
  return it == node_by_key_.end() ? kNone : it->second;
}

uint32_t SemanticGraph::FindItem(uint64_t id) const {
  auto it = item_by_id_.find(id);
  return it == item_by_id_.end() ? kNone : it->second;
}

uint32_t SemanticGraph::FindPredicate(absl::string_view predicate) const {
  auto it = predicate_ids_.find(std::string(predicate));
  return it == predicate_ids_.end() ? kNone : it->second;
}

uint32_t SemanticGraph::InternPredicate(const std::string& predicate) {
  auto [it, inserted] =
      predicate_ids_.emplace(predicate, static_cast<uint32_t>(predicates_.size()));
  if (inserted) predicates_.push_back(predicate);
  return it->second;
}

uint32_t SemanticGraph::AddNode(std::string key, std::string name, std::string type) {
  const auto slot = static_cast<uint32_t>(nodes_.size());
  node_by_key_[key] = slot;
  Node node;
  node.key = std::move(key);
  node.name = std::move(name);
  node.type = std::move(type);
  nodes_.push_back(std::move(node));
  return slot;
}

void SemanticGraph::UpdateNode(uint32_t slot, std::string name, std::string type) {
  nodes_[slot].name = std::move(name);
  nodes_[slot].type = std::move(type);
}

void SemanticGraph::RemoveNode(uint32_t slot) {
  Node& node = nodes_[slot];
  node_by_key_.erase(node.key);
  node.live = false;
  node.items.clear();
  node.items.shrink_to_fit();
}

uint32_t SemanticGraph::AddItem(Item item, const CodeParams& params, const int8_t* codes) {
  const auto slot = static_cast<uint32_t>(items_.size());
  item_by_id_[item.id] = slot;
  nodes_[item.subject].items.push_back(slot);
  ++nodes_[item.subject].live_items;
  if (item.object != kNone && item.object != item.subject) {
    nodes_[item.object].items.push_back(slot);
    ++nodes_[item.object].live_items;
  }
  next_item_id_ = std::max(next_item_id_, item.id + 1);
  items_.push_back(item);
  params_.push_back(params);
  const size_t bytes = layout_.code_bytes();
  codes_.resize(codes_.size() + bytes);
  std::memcpy(codes_.data() + size_t{slot} * bytes, codes, bytes);
  ++live_items_;
  return slot;
}

void SemanticGraph::RemoveItem(uint32_t slot) {
  Item& item = items_[slot];
  if (!item.live) return;
  item.live = false;
  item_by_id_.erase(item.id);
  --nodes_[item.subject].live_items;
  if (item.object != kNone && item.object != item.subject) --nodes_[item.object].live_items;
  --live_items_;
}

void SemanticGraph::SetFunctional(const std::string& predicate, bool functional) {
  if (functional) {
    functional_.insert(predicate);
  } else {
    functional_.erase(predicate);
  }
}

SemanticGraph::Item ToGraphItem(const ella::memory::storage::KnowledgeItemRecord& r, uint64_t id,
                                uint32_t subject, uint32_t object, uint32_t predicate) {
  SemanticGraph::Item item;
  item.id = id;
  item.subject = subject;
  item.object = object;
  item.predicate = predicate;
  item.source = static_cast<KnowledgeSource>(r.source());
  item.learned_at = r.learned_at_us();
  item.valid_from = r.valid_from_us();
  item.valid_to = r.has_valid_to() ? r.valid_to_us() : kOpenEnd;
  item.superseded_at = r.superseded_by() != 0 ? r.superseded_at_us() : kOpenEnd;
  item.original_valid_to = r.had_valid_to() ? r.original_valid_to_us() : kOpenEnd;
  item.confidence = r.confidence();
  item.literal = r.object_literal().substr(0, SemanticGraph::kLiteralBytes);
  item.record_bytes = r.ByteSizeLong();
  return item;
}

CompiledKnowledgeFilter::CompiledKnowledgeFilter(const SemanticGraph& graph,
                                                 const KnowledgeFilter& filter, TimeMicros now)
    : node_types(filter.node_types),
      sources(filter.sources),
      valid_at(filter.valid_at.value_or(now)),
      known_at(filter.known_at),
      any_validity(filter.any_validity) {
  for (KnowledgeSource& s : sources) {
    if (s == KnowledgeSource::kUnspecified) s = KnowledgeSource::kObservation;
  }
  filter_predicates = !filter.predicates.empty();
  for (const std::string& p : filter.predicates) {
    const uint32_t id = graph.FindPredicate(p);
    if (id != SemanticGraph::kNone) predicates.push_back(id);
  }
  if (filter_predicates && predicates.empty()) matches_nothing = true;
}

bool CompiledKnowledgeFilter::Matches(const SemanticGraph& graph,
                                      const SemanticGraph::Item& item) const {
  if (!item.live) return false;
  if (known_at && item.learned_at > *known_at) return false;
  if (!any_validity) {
    // As known at known_at: a closure learned later had not happened yet.
    const TimeMicros end =
        known_at && item.superseded_at > *known_at ? item.original_valid_to : item.valid_to;
    if (valid_at < item.valid_from || valid_at >= end) return false;
  }
  if (filter_predicates &&
      std::find(predicates.begin(), predicates.end(), item.predicate) == predicates.end()) {
    return false;
  }
  if (!sources.empty() && std::find(sources.begin(), sources.end(), item.source) == sources.end()) {
    return false;
  }
  if (!node_types.empty()) {
    const auto has_type = [&](uint32_t slot) {
      graph.mutex().AssertReaderHeld();
      return slot != SemanticGraph::kNone && std::find(node_types.begin(), node_types.end(),
                                                       graph.node(slot).type) != node_types.end();
    };
    if (!has_type(item.subject) && !has_type(item.object)) return false;
  }
  return true;
}

}  // namespace ella::engine
