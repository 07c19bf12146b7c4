#include "semantic_memory_service.h"

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"
#include "ella/server/proto_convert.h"
#include "ella/server/semantic_convert.h"
#include "reactor_util.h"

namespace ella::server {

grpc::ServerUnaryReactor* SemanticMemoryService::UpsertNodes(grpc::CallbackServerContext* context,
                                                             const v1::UpsertNodesRequest* request,
                                                             v1::UpsertNodesResponse* response) {
  return HandleAgentCall(
      context, auth_, "UpsertNodes", request->agent_id(), true, [&]() -> absl::Status {
        std::vector<engine::SemanticNode> nodes;
        for (int i = 0; i < request->nodes_size(); ++i) {
          ASSIGN_OR_RETURN(engine::SemanticNode node,
                           FromProto(request->nodes(i), absl::StrCat("nodes[", i, "]")));
          nodes.push_back(std::move(node));
        }
        ASSIGN_OR_RETURN(auto stored,
                         engine_->semantic().UpsertNodes(request->agent_id(), std::move(nodes)));
        for (const engine::SemanticNode& n : stored.first) ToProto(n, *response->add_nodes());
        response->set_created(stored.second);
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SemanticMemoryService::GetNode(grpc::CallbackServerContext* context,
                                                         const v1::GetNodeRequest* request,
                                                         v1::GetNodeResponse* response) {
  return HandleAgentCall(
      context, auth_, "GetNode", request->agent_id(), false, [&]() -> absl::Status {
        engine::SemanticStore& store = engine_->semantic();
        ASSIGN_OR_RETURN(engine::SemanticNode node,
                         store.GetNode(request->agent_id(), request->name()));
        ToProto(node, *response->mutable_node());
        if (request->include_items()) {
          ASSIGN_OR_RETURN(auto items, store.NodeItems(request->agent_id(), request->name()));
          for (const engine::KnowledgeItem& i : items) ToProto(i, *response->add_items());
        }
        if (request->max_event_ids() > 0) {
          if (request->max_event_ids() > engine_->limits().max_events_per_batch) {
            return absl::ResourceExhaustedError(absl::StrCat(
                "max_event_ids: exceeds the limit of ", engine_->limits().max_events_per_batch));
          }
          ASSIGN_OR_RETURN(auto events, store.EventsNaming(request->agent_id(), request->name(),
                                                           request->max_event_ids()));
          response->mutable_event_ids()->Add(events.begin(), events.end());
        }
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SemanticMemoryService::ListNodes(grpc::CallbackServerContext* context,
                                                           const v1::ListNodesRequest* request,
                                                           v1::ListNodesResponse* response) {
  return HandleAgentCall(
      context, auth_, "ListNodes", request->agent_id(), false, [&]() -> absl::Status {
        const std::vector<std::string> types(request->types().begin(), request->types().end());
        ASSIGN_OR_RETURN(
            auto page, engine_->semantic().ListNodes(request->agent_id(), types,
                                                     request->page_size(), request->page_token()));
        for (const engine::SemanticNode& n : page.nodes) ToProto(n, *response->add_nodes());
        response->set_next_page_token(page.next_page_token);
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SemanticMemoryService::DeleteNode(grpc::CallbackServerContext* context,
                                                            const v1::DeleteNodeRequest* request,
                                                            v1::DeleteNodeResponse* response) {
  return HandleAgentCall(context, auth_, "DeleteNode", request->agent_id(), true,
                         [&]() -> absl::Status {
                           absl::StatusOr<uint64_t> deleted =
                               engine_->semantic().DeleteNode(request->agent_id(), request->name());
                           if (deleted.ok()) response->set_deleted_items(*deleted);
                           return deleted.status();
                         });
}

grpc::ServerUnaryReactor* SemanticMemoryService::DeclarePredicates(
    grpc::CallbackServerContext* context, const v1::DeclarePredicatesRequest* request,
    v1::DeclarePredicatesResponse* response) {
  return HandleAgentCall(
      context, auth_, "DeclarePredicates", request->agent_id(), true, [&]() -> absl::Status {
        std::vector<engine::PredicateSpec> predicates;
        for (const v1::Predicate& p : request->predicates()) {
          predicates.push_back({p.name(), p.functional()});
        }
        ASSIGN_OR_RETURN(auto declared,
                         engine_->semantic().DeclarePredicates(request->agent_id(), predicates));
        for (const engine::PredicateSpec& p : declared) {
          v1::Predicate* out = response->add_predicates();
          out->set_name(p.name);
          out->set_functional(p.functional);
        }
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SemanticMemoryService::AddKnowledge(
    grpc::CallbackServerContext* context, const v1::AddKnowledgeRequest* request,
    v1::AddKnowledgeResponse* response) {
  return HandleAgentCall(
      context, auth_, "AddKnowledge", request->agent_id(), true, [&]() -> absl::Status {
        std::vector<engine::KnowledgeItem> items;
        for (int i = 0; i < request->items_size(); ++i) {
          ASSIGN_OR_RETURN(engine::KnowledgeItem item,
                           FromProto(request->items(i), absl::StrCat("items[", i, "]")));
          items.push_back(std::move(item));
        }
        ASSIGN_OR_RETURN(auto added,
                         engine_->semantic().AddKnowledge(request->agent_id(), std::move(items),
                                                          request->create_missing_nodes()));
        response->mutable_item_ids()->Add(added.item_ids.begin(), added.item_ids.end());
        response->mutable_closed_item_ids()->Add(added.closed_item_ids.begin(),
                                                 added.closed_item_ids.end());
        response->set_created_nodes(added.created_nodes);
        response->set_unchanged_items(added.unchanged_items);
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SemanticMemoryService::QueryKnowledge(
    grpc::CallbackServerContext* context, const v1::QueryKnowledgeRequest* request,
    v1::QueryKnowledgeResponse* response) {
  return HandleAgentCall(
      context, auth_, "QueryKnowledge", request->agent_id(), false, [&]() -> absl::Status {
        ASSIGN_OR_RETURN(engine::KnowledgeQuery query, FromProto(*request));
        ASSIGN_OR_RETURN(auto result, engine_->semantic().Query(request->agent_id(), query));
        for (const engine::ScoredKnowledge& s : result.results) {
          ToProto(s, *response->add_results());
        }
        response->set_candidates(result.candidates);
        response->set_elapsed_us(result.elapsed_us);
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SemanticMemoryService::Neighbors(grpc::CallbackServerContext* context,
                                                           const v1::NeighborsRequest* request,
                                                           v1::NeighborsResponse* response) {
  return HandleAgentCall(
      context, auth_, "Neighbors", request->agent_id(), false, [&]() -> absl::Status {
        ASSIGN_OR_RETURN(engine::NeighborsQuery query, FromProto(*request));
        ASSIGN_OR_RETURN(auto result, engine_->semantic().Neighbors(request->agent_id(), query));
        for (const auto& [node, distance] : result.nodes) {
          v1::NodeAtDistance* out = response->add_nodes();
          ToProto(node, *out->mutable_node());
          out->set_distance(distance);
        }
        for (const engine::KnowledgeItem& i : result.items) ToProto(i, *response->add_items());
        response->set_truncated(result.truncated);
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SemanticMemoryService::MultiHop(grpc::CallbackServerContext* context,
                                                          const v1::MultiHopRequest* request,
                                                          v1::MultiHopResponse* response) {
  return HandleAgentCall(
      context, auth_, "MultiHop", request->agent_id(), false, [&]() -> absl::Status {
        ASSIGN_OR_RETURN(engine::MultiHopQuery query, FromProto(*request));
        ASSIGN_OR_RETURN(auto result, engine_->semantic().MultiHop(request->agent_id(), query));
        for (const engine::ScoredKnowledge& s : result.results)
          ToProto(s, *response->add_results());
        for (const auto& [node, mass] : result.nodes) {
          v1::ScoredNode* out = response->add_nodes();
          ToProto(node, *out->mutable_node());
          out->set_graph(mass);
        }
        for (const std::string& seed : result.seeds) response->add_seeds(seed);
        response->set_candidates(result.candidates);
        response->set_elapsed_us(result.elapsed_us);
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SemanticMemoryService::History(grpc::CallbackServerContext* context,
                                                         const v1::HistoryRequest* request,
                                                         v1::HistoryResponse* response) {
  return HandleAgentCall(
      context, auth_, "History", request->agent_id(), false, [&]() -> absl::Status {
        ASSIGN_OR_RETURN(auto items,
                         engine_->semantic().History(request->agent_id(), request->subject(),
                                                     request->predicate()));
        for (const engine::KnowledgeItem& i : items) ToProto(i, *response->add_items());
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SemanticMemoryService::ImportSeedKnowledge(
    grpc::CallbackServerContext* context, const v1::ImportSeedKnowledgeRequest* request,
    v1::ImportSeedKnowledgeResponse* response) {
  return HandleAgentCall(
      context, auth_, "ImportSeedKnowledge", request->agent_id(), true, [&]() -> absl::Status {
        if (!request->has_time()) {
          return absl::InvalidArgumentError(
              "time: required (learned_at and valid_from of the seed items)");
        }
        ASSIGN_OR_RETURN(engine::TimeMicros time, FromTimestamp(request->time(), "time"));
        ASSIGN_OR_RETURN(auto imported, engine_->semantic().ImportSeed(request->agent_id(),
                                                                       request->json(), time));
        response->set_nodes(imported.nodes);
        response->set_items(imported.items);
        response->set_unchanged_items(imported.unchanged_items);
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SemanticMemoryService::Context(grpc::CallbackServerContext* context,
                                                         const v1::ContextRequest* request,
                                                         v1::ContextResponse* response) {
  // Marking the events as accessed writes.
  return HandleAgentCall(
      context, auth_, "Context", request->agent_id(), !request->read_only(), [&]() -> absl::Status {
        ASSIGN_OR_RETURN(engine::ContextQuery query, FromProto(*request));
        query.interrupted = InterruptionOf(context);
        ASSIGN_OR_RETURN(auto result, engine_->Context(request->agent_id(), query));
        for (const engine::ScoredEvent& e : result.events) {
          ToProto(e, *response->add_events());
        }
        for (const engine::ScoredKnowledge& s : result.items) {
          ToProto(s, *response->add_items());
        }
        for (const std::string& seed : result.seeds) response->add_seeds(seed);
        response->set_elapsed_us(result.elapsed_us);
        return absl::OkStatus();
      });
}

}  // namespace ella::server
