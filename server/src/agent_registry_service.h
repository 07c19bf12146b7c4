#pragma once

#include "authorizer.h"
#include "ella/engine/engine.h"
#include "ella/memory/v1/agent_registry.grpc.pb.h"

namespace ella::server {

/// ella.memory.v1.AgentRegistry: translates and delegates to engine::AgentRegistry.
class AgentRegistryService final : public ella::memory::v1::AgentRegistry::CallbackService {
 public:
  /// Creating and deleting agents needs an admin token; reading one needs access to it.
  AgentRegistryService(engine::Engine* engine, const Authorizer* auth)
      : engine_(engine), auth_(auth) {}

  grpc::ServerUnaryReactor* CreateAgent(grpc::CallbackServerContext* context,
                                        const ella::memory::v1::CreateAgentRequest* request,
                                        ella::memory::v1::Agent* response) override;
  grpc::ServerUnaryReactor* GetAgent(grpc::CallbackServerContext* context,
                                     const ella::memory::v1::GetAgentRequest* request,
                                     ella::memory::v1::Agent* response) override;
  grpc::ServerUnaryReactor* ListAgents(grpc::CallbackServerContext* context,
                                       const ella::memory::v1::ListAgentsRequest* request,
                                       ella::memory::v1::ListAgentsResponse* response) override;
  grpc::ServerUnaryReactor* DeleteAgent(grpc::CallbackServerContext* context,
                                        const ella::memory::v1::DeleteAgentRequest* request,
                                        ella::memory::v1::DeleteAgentResponse* response) override;

 private:
  engine::Engine* engine_;
  const Authorizer* auth_;
};

}  // namespace ella::server
