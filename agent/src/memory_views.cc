#include "memory_views.h"

namespace ella::agent {
namespace {

KnownFact FactOf(const v1::KnowledgeItem& item) {
  return {item.subject(), item.predicate(), item.object(), item.object_literal(), item.text()};
}

}  // namespace

RecalledEvent RecalledOf(const v1::Event& e) {
  return {TimeOf(e.created_at()), e.place(), e.description(),
          std::vector<std::string>(e.names().begin(), e.names().end())};
}

absl::Time TimeOf(const google::protobuf::Timestamp& t) {
  return absl::FromUnixSeconds(t.seconds()) + absl::Nanoseconds(t.nanos());
}

google::protobuf::Timestamp TimestampOf(absl::Time t) {
  google::protobuf::Timestamp out;
  const int64_t seconds = absl::ToUnixSeconds(t);
  out.set_seconds(seconds);
  out.set_nanos(static_cast<int32_t>(absl::ToInt64Nanoseconds(t - absl::FromUnixSeconds(seconds))));
  return out;
}

Memories MemoriesOf(const v1::ContextResponse& context) {
  Memories m;
  for (const v1::ScoredEvent& e : context.events()) m.events.push_back(RecalledOf(e.event()));
  for (const v1::ScoredKnowledge& k : context.items()) m.knowledge.push_back(FactOf(k.item()));
  return m;
}

Memories MemoriesOf(const v1::RetrieveResponse& retrieved) {
  Memories m;
  for (const v1::ScoredEvent& e : retrieved.results()) m.events.push_back(RecalledOf(e.event()));
  return m;
}

v1::DeclarePredicatesRequest ConversationPredicates(const std::string& agent_id) {
  v1::DeclarePredicatesRequest request;
  request.set_agent_id(agent_id);
  for (const char* functional : {"held_at", "starts_at"}) {
    v1::Predicate* p = request.add_predicates();
    p->set_name(functional);
    p->set_functional(true);
  }
  return request;
}

v1::AddKnowledgeRequest KnowledgeWriteOf(const std::string& agent_id,
                                         const std::vector<ExtractedFact>& facts,
                                         uint64_t source_event_id, absl::Time time) {
  v1::AddKnowledgeRequest request;
  request.set_agent_id(agent_id);
  request.set_create_missing_nodes(true);
  for (const ExtractedFact& f : facts) {
    v1::KnowledgeItem* item = request.add_items();
    item->set_subject(f.subject);
    item->set_predicate(f.predicate);
    item->set_object(f.object);
    item->set_object_literal(f.value);
    item->set_text(f.text);
    item->set_source(v1::KNOWLEDGE_SOURCE_CONVERSATION);
    item->set_source_event_id(source_event_id);
    *item->mutable_learned_at() = TimestampOf(time);
    *item->mutable_valid_from() = TimestampOf(time);
    item->set_confidence(f.confidence);
  }
  return request;
}

}  // namespace ella::agent
