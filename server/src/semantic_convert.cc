#include "ella/server/semantic_convert.h"

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"
#include "ella/server/proto_convert.h"

namespace ella::server {
namespace {

/// Sets `out` from an optional timestamp field, or returns why it cannot.
#define ELLA_ASSIGN_TIME(out, has, value, field)                                                 \
  do {                                                                                           \
    absl::StatusOr<std::optional<engine::TimeMicros>> parsed_ = OptionalTime(has, value, field); \
    if (!parsed_.ok()) return parsed_.status();                                                  \
    out = *parsed_;                                                                              \
  } while (false)

}  // namespace

absl::StatusOr<engine::SemanticNode> FromProto(const v1::Node& node, absl::string_view field) {
  engine::SemanticNode out;
  out.name = node.name();
  out.type = node.type();
  out.description = node.description();
  out.attributes.insert(node.attributes().begin(), node.attributes().end());
  out.location = FromProto(node.has_location(), node.location());
  ELLA_ASSIGN_TIME(out.first_seen, node.has_first_seen(), node.first_seen(),
                   absl::StrCat(field, ".first_seen"));
  ELLA_ASSIGN_TIME(out.last_seen, node.has_last_seen(), node.last_seen(),
                   absl::StrCat(field, ".last_seen"));
  out.text_embedding.assign(node.text_embedding().begin(), node.text_embedding().end());
  return out;
}

void ToProto(const engine::SemanticNode& node, v1::Node& out) {
  out.set_name(node.name);
  out.set_key(node.key);
  out.set_type(node.type);
  out.set_description(node.description);
  out.mutable_attributes()->insert(node.attributes.begin(), node.attributes.end());
  if (node.location) ToProto(*node.location, *out.mutable_location());
  if (node.first_seen) *out.mutable_first_seen() = ToTimestamp(*node.first_seen);
  if (node.last_seen) *out.mutable_last_seen() = ToTimestamp(*node.last_seen);
  out.mutable_text_embedding()->Add(node.text_embedding.begin(), node.text_embedding.end());
  out.set_item_count(node.item_count);
}

absl::StatusOr<engine::KnowledgeItem> FromProto(const v1::KnowledgeItem& item,
                                                absl::string_view field) {
  engine::KnowledgeItem out;
  out.item_id = item.item_id();
  out.subject = item.subject();
  out.predicate = item.predicate();
  out.object = item.object();
  out.object_literal = item.object_literal();
  out.text = item.text();
  out.source = static_cast<engine::KnowledgeSource>(item.source());
  out.source_event_id = item.source_event_id();
  ELLA_ASSIGN_TIME(out.learned_at, item.has_learned_at(), item.learned_at(),
                   absl::StrCat(field, ".learned_at"));
  ELLA_ASSIGN_TIME(out.valid_from, item.has_valid_from(), item.valid_from(),
                   absl::StrCat(field, ".valid_from"));
  ELLA_ASSIGN_TIME(out.valid_to, item.has_valid_to(), item.valid_to(),
                   absl::StrCat(field, ".valid_to"));
  out.confidence = item.confidence();
  out.text_embedding.assign(item.text_embedding().begin(), item.text_embedding().end());
  return out;
}

void ToProto(const engine::KnowledgeItem& item, v1::KnowledgeItem& out) {
  out.set_item_id(item.item_id);
  out.set_subject(item.subject);
  out.set_predicate(item.predicate);
  out.set_object(item.object);
  out.set_object_literal(item.object_literal);
  out.set_text(item.text);
  out.set_source(static_cast<v1::KnowledgeSource>(item.source));
  out.set_source_event_id(item.source_event_id);
  if (item.learned_at) *out.mutable_learned_at() = ToTimestamp(*item.learned_at);
  if (item.valid_from) *out.mutable_valid_from() = ToTimestamp(*item.valid_from);
  if (item.valid_to) *out.mutable_valid_to() = ToTimestamp(*item.valid_to);
  out.set_confidence(item.confidence);
  out.mutable_text_embedding()->Add(item.text_embedding.begin(), item.text_embedding.end());
  out.set_superseded_by(item.superseded_by);
  if (item.superseded_at) *out.mutable_superseded_at() = ToTimestamp(*item.superseded_at);
}

void ToProto(const engine::ScoredKnowledge& s, v1::ScoredKnowledge& out) {
  ToProto(s.item, *out.mutable_item());
  out.set_score(s.score);
  out.set_similarity(s.similarity);
  out.set_graph(s.graph);
  out.set_keywords(s.keywords);
  out.set_similarity_normalized(s.similarity_normalized);
  out.set_graph_normalized(s.graph_normalized);
  out.set_keywords_normalized(s.keywords_normalized);
}

absl::StatusOr<engine::KnowledgeFilter> FromProto(const v1::KnowledgeFilter& f) {
  engine::KnowledgeFilter out;
  out.node_types.assign(f.node_types().begin(), f.node_types().end());
  out.predicates.assign(f.predicates().begin(), f.predicates().end());
  for (int s : f.sources()) out.sources.push_back(static_cast<engine::KnowledgeSource>(s));
  ELLA_ASSIGN_TIME(out.valid_at, f.has_valid_at(), f.valid_at(), "filter.valid_at");
  ELLA_ASSIGN_TIME(out.known_at, f.has_known_at(), f.known_at(), "filter.known_at");
  out.any_validity = f.any_validity();
  return out;
}

absl::StatusOr<engine::KnowledgeQuery> FromProto(const v1::QueryKnowledgeRequest& request) {
  engine::KnowledgeQuery out;
  out.text = request.text();
  out.text_embedding.assign(request.text_embedding().begin(), request.text_embedding().end());
  out.top_k = request.top_k();
  ASSIGN_OR_RETURN(engine::KnowledgeFilter filter, FromProto(request.filter()));
  out.filter = std::move(filter);
  return out;
}

absl::StatusOr<engine::NeighborsQuery> FromProto(const v1::NeighborsRequest& request) {
  engine::NeighborsQuery out;
  out.name = request.name();
  out.hops = request.hops() == 0 ? 1 : request.hops();
  out.max_nodes = request.max_nodes();
  ASSIGN_OR_RETURN(engine::KnowledgeFilter filter, FromProto(request.filter()));
  out.filter = std::move(filter);
  return out;
}

absl::StatusOr<engine::MultiHopQuery> FromProto(const v1::MultiHopRequest& request) {
  engine::MultiHopQuery out;
  out.text = request.text();
  out.text_embedding.assign(request.text_embedding().begin(), request.text_embedding().end());
  out.seeds.assign(request.seeds().begin(), request.seeds().end());
  out.top_k = request.top_k();
  ASSIGN_OR_RETURN(engine::KnowledgeFilter filter, FromProto(request.filter()));
  out.filter = std::move(filter);
  const v1::MultiHopWeights& w = request.weights();
  if (w.similarity() != 0.0 || w.graph() != 0.0 || w.keywords() != 0.0) {
    out.similarity_weight = w.similarity();
    out.graph_weight = w.graph();
    out.keyword_weight = w.keywords();
  }
  if (request.restart_probability() != 0.0) out.restart_probability = request.restart_probability();
  return out;
}

absl::StatusOr<engine::ContextQuery> FromProto(const v1::ContextRequest& request) {
  engine::ContextQuery out;
  if (!request.has_time()) return absl::InvalidArgumentError("time: required");
  ASSIGN_OR_RETURN(engine::TimeMicros time, FromTimestamp(request.time(), "time"));
  out.time = time;
  out.location = FromProto(request.has_location(), request.location());
  out.text = request.text();
  out.top_events = request.top_events() == 0 ? 10 : request.top_events();
  out.top_items = request.top_items() == 0 ? 10 : request.top_items();
  out.read_only = request.read_only();
  return out;
}

}  // namespace ella::server
