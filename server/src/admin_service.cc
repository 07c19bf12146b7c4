#include "admin_service.h"

#include "absl/strings/str_cat.h"
#include "ella/server/proto_convert.h"
#include "reactor_util.h"

namespace ella::server {
namespace {

namespace v1 = ella::memory::v1;

void TokenToProto(const engine::AccessToken& token, v1::AccessToken& out) {
  out.set_token_id(token.token_id);
  out.set_name(token.name);
  out.set_role(static_cast<v1::Role>(static_cast<int>(token.role)));
  for (const std::string& a : token.agent_ids) out.add_agent_ids(a);
  *out.mutable_created_at() = ToTimestamp(token.created_at);
}

}  // namespace

grpc::ServerUnaryReactor* AdminService::CreateToken(grpc::CallbackServerContext* context,
                                                    const v1::CreateTokenRequest* request,
                                                    v1::CreateTokenResponse* response) {
  if (absl::Status s = auth_->CheckAdmin(*context); !s.ok()) {
    return FinishUnary(context, "CreateToken", s);
  }
  if (request->role() == v1::ROLE_UNSPECIFIED || !v1::Role_IsValid(request->role())) {
    return FinishUnary(context, "CreateToken",
                       absl::InvalidArgumentError("role: must be agent, observer or admin"));
  }
  absl::StatusOr<std::pair<engine::AccessToken, std::string>> created = engine_->tokens().Create(
      request->name(), static_cast<engine::Role>(request->role()),
      {request->agent_ids().begin(), request->agent_ids().end()}, WallClockNow());
  if (created.ok()) {
    TokenToProto(created->first, *response->mutable_token());
    response->set_secret(created->second);
    spdlog::info("created {} token {} ({})", engine::RoleName(created->first.role),
                 created->first.token_id, created->first.name);
  }
  return FinishUnary(context, "CreateToken", created.status());
}

grpc::ServerUnaryReactor* AdminService::ListTokens(grpc::CallbackServerContext* context,
                                                   const v1::ListTokensRequest* /*request*/,
                                                   v1::ListTokensResponse* response) {
  if (absl::Status s = auth_->CheckAdmin(*context); !s.ok()) {
    return FinishUnary(context, "ListTokens", s);
  }
  for (const engine::AccessToken& token : engine_->tokens().List()) {
    TokenToProto(token, *response->add_tokens());
  }
  return FinishUnary(context, "ListTokens", absl::OkStatus());
}

grpc::ServerUnaryReactor* AdminService::RevokeToken(grpc::CallbackServerContext* context,
                                                    const v1::RevokeTokenRequest* request,
                                                    v1::RevokeTokenResponse* /*response*/) {
  if (absl::Status s = auth_->CheckAdmin(*context); !s.ok()) {
    return FinishUnary(context, "RevokeToken", s);
  }
  absl::Status status = engine_->tokens().Revoke(request->token_id());
  if (status.ok()) spdlog::info("revoked token {}", request->token_id());
  return FinishUnary(context, "RevokeToken", status);
}

grpc::ServerUnaryReactor* AdminService::Checkpoint(grpc::CallbackServerContext* context,
                                                   const v1::CheckpointRequest* request,
                                                   v1::CheckpointResponse* response) {
  if (absl::Status s = auth_->CheckAdmin(*context); !s.ok()) {
    return FinishUnary(context, "Checkpoint", s);
  }
  absl::StatusOr<uint64_t> bytes = engine_->Checkpoint(request->out_dir());
  if (bytes.ok()) {
    response->set_out_dir(request->out_dir());
    response->set_bytes(*bytes);
    spdlog::info("checkpoint written to {} ({} bytes)", request->out_dir(), *bytes);
  }
  return FinishUnary(context, "Checkpoint", bytes.status());
}

}  // namespace ella::server
