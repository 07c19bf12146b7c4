#pragma once

#include "authorizer.h"
#include "ella/engine/engine.h"
#include "ella/memory/v1/admin.grpc.pb.h"

namespace ella::server {

/// ella.memory.v1.Admin: access tokens, checkpoints and agent archives; every call needs an
/// admin token.
class AdminService final : public ella::memory::v1::Admin::CallbackService {
 public:
  AdminService(engine::Engine* engine, const Authorizer* auth) : engine_(engine), auth_(auth) {}

  grpc::ServerUnaryReactor* CreateToken(grpc::CallbackServerContext* context,
                                        const ella::memory::v1::CreateTokenRequest* request,
                                        ella::memory::v1::CreateTokenResponse* response) override;
  grpc::ServerUnaryReactor* ListTokens(grpc::CallbackServerContext* context,
                                       const ella::memory::v1::ListTokensRequest* request,
                                       ella::memory::v1::ListTokensResponse* response) override;
  grpc::ServerUnaryReactor* RevokeToken(grpc::CallbackServerContext* context,
                                        const ella::memory::v1::RevokeTokenRequest* request,
                                        ella::memory::v1::RevokeTokenResponse* response) override;
  grpc::ServerUnaryReactor* Checkpoint(grpc::CallbackServerContext* context,
                                       const ella::memory::v1::CheckpointRequest* request,
                                       ella::memory::v1::CheckpointResponse* response) override;
  grpc::ServerWriteReactor<ella::memory::v1::AgentArchiveChunk>* ExportAgent(
      grpc::CallbackServerContext* context,
      const ella::memory::v1::ExportAgentRequest* request) override;
  grpc::ServerReadReactor<ella::memory::v1::AgentArchiveChunk>* ImportAgent(
      grpc::CallbackServerContext* context,
      ella::memory::v1::ImportAgentResponse* response) override;

 private:
  engine::Engine* engine_;
  const Authorizer* auth_;
};

}  // namespace ella::server
