#pragma once

#include "authorizer.h"
#include "ella/engine/engine.h"
#include "ella/memory/v1/semantic_memory.grpc.pb.h"

namespace ella::server {

/// ella.memory.v1.SemanticMemory: translates and delegates to engine::SemanticStore.
class SemanticMemoryService final : public ella::memory::v1::SemanticMemory::CallbackService {
 public:
  SemanticMemoryService(engine::Engine* engine, const Authorizer* auth)
      : engine_(engine), auth_(auth) {}

#define ELLA_SEMANTIC_RPC(Method, Request, Response)                         \
  grpc::ServerUnaryReactor* Method(grpc::CallbackServerContext* context,     \
                                   const ella::memory::v1::Request* request, \
                                   ella::memory::v1::Response* response) override;
  ELLA_SEMANTIC_RPC(UpsertNodes, UpsertNodesRequest, UpsertNodesResponse)
  ELLA_SEMANTIC_RPC(GetNode, GetNodeRequest, GetNodeResponse)
  ELLA_SEMANTIC_RPC(ListNodes, ListNodesRequest, ListNodesResponse)
  ELLA_SEMANTIC_RPC(DeleteNode, DeleteNodeRequest, DeleteNodeResponse)
  ELLA_SEMANTIC_RPC(DeclarePredicates, DeclarePredicatesRequest, DeclarePredicatesResponse)
  ELLA_SEMANTIC_RPC(AddKnowledge, AddKnowledgeRequest, AddKnowledgeResponse)
  ELLA_SEMANTIC_RPC(QueryKnowledge, QueryKnowledgeRequest, QueryKnowledgeResponse)
  ELLA_SEMANTIC_RPC(Neighbors, NeighborsRequest, NeighborsResponse)
  ELLA_SEMANTIC_RPC(MultiHop, MultiHopRequest, MultiHopResponse)
  ELLA_SEMANTIC_RPC(History, HistoryRequest, HistoryResponse)
  ELLA_SEMANTIC_RPC(ImportSeedKnowledge, ImportSeedKnowledgeRequest, ImportSeedKnowledgeResponse)
  ELLA_SEMANTIC_RPC(Context, ContextRequest, ContextResponse)
#undef ELLA_SEMANTIC_RPC

 private:
  engine::Engine* engine_;
  const Authorizer* auth_;
};

}  // namespace ella::server
