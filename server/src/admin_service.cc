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

/// Bytes per ExportAgent message: far below the default 4 MiB message limit of other gRPC
/// clients, large enough that the per-message cost is small.
constexpr size_t kExportChunkBytes = 1u << 20;

/// Streams one agent's archive; deletes itself when gRPC is done with it.
class ExportAgentReactor final : public grpc::ServerWriteReactor<v1::AgentArchiveChunk> {
 public:
  ExportAgentReactor(engine::Engine* engine, const std::string& agent_id,
                     const absl::Status& access)
      : agent_id_(agent_id) {
    if (!access.ok()) {
      Finish(ToGrpcStatus(access));
      return;
    }
    absl::StatusOr<std::unique_ptr<engine::AgentExport>> out = engine->ExportAgent(agent_id);
    if (!out.ok()) {
      Finish(ToGrpcStatus(out.status()));
      return;
    }
    export_ = *std::move(out);
    WriteNext();
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {  // client gone or call cancelled
      Finish(grpc::Status(grpc::StatusCode::CANCELLED, "stream cancelled"));
      return;
    }
    WriteNext();
  }

  void OnDone() override { delete this; }

 private:
  void WriteNext() {
    absl::StatusOr<bool> more = export_->Next(*chunk_.mutable_data(), kExportChunkBytes);
    if (!more.ok()) {
      spdlog::error("ExportAgent {} failed: {}", agent_id_, more.status().ToString());
      Finish(ToGrpcStatus(more.status()));
      return;
    }
    if (!*more) {
      spdlog::info("exported agent {} ({} records, {} bytes)", agent_id_, export_->records(),
                   export_->bytes());
      Finish(grpc::Status::OK);
      return;
    }
    StartWrite(&chunk_);
  }

  std::string agent_id_;
  std::unique_ptr<engine::AgentExport> export_;
  v1::AgentArchiveChunk chunk_;
};

/// Reads one archive as it streams in; deletes itself when gRPC is done with it.
class ImportAgentReactor final : public grpc::ServerReadReactor<v1::AgentArchiveChunk> {
 public:
  ImportAgentReactor(engine::Engine* engine, v1::ImportAgentResponse* response,
                     const absl::Status& access)
      : engine_(engine), response_(response) {
    if (!access.ok()) {
      Finish(ToGrpcStatus(access));
      return;
    }
    StartRead(&chunk_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {  // the client has sent everything (or went away: Finish then goes nowhere)
      Complete();
      return;
    }
    if (import_ == nullptr) {
      engine::ImportOptions options;
      options.replace = chunk_.replace();
      import_ = engine_->ImportAgent(options);
    }
    bytes_ += chunk_.data().size();
    if (absl::Status s = import_->Append(chunk_.data()); !s.ok()) {
      Fail(s);
      return;
    }
    StartRead(&chunk_);
  }

  void OnDone() override { delete this; }

 private:
  void Complete() {
    if (import_ == nullptr) {
      Fail(absl::InvalidArgumentError("archive: the stream was empty"));
      return;
    }
    absl::StatusOr<engine::AgentInfo> agent = import_->Finish();
    if (!agent.ok()) {
      Fail(agent.status());
      return;
    }
    ToProto(*agent, *response_->mutable_agent());
    response_->set_records(import_->records());
    response_->set_bytes(bytes_);
    spdlog::info("imported agent {} ({} records, {} bytes)", agent->agent_id, import_->records(),
                 bytes_);
    Finish(grpc::Status::OK);
  }

  void Fail(const absl::Status& status) {
    spdlog::warn("ImportAgent rejected: {}", status.ToString());
    // Nothing of the archive stays: the import undoes its writes when it goes.
    import_.reset();
    Finish(ToGrpcStatus(status));
  }

  engine::Engine* engine_;
  v1::ImportAgentResponse* response_;
  std::unique_ptr<engine::AgentImport> import_;
  v1::AgentArchiveChunk chunk_;
  uint64_t bytes_ = 0;
};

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
  for (std::string& id : engine_->tokens().RevokedIds()) {
    response->add_revoked_token_ids(std::move(id));
  }
  return FinishUnary(context, "ListTokens", absl::OkStatus());
}

grpc::ServerUnaryReactor* AdminService::RevokeToken(grpc::CallbackServerContext* context,
                                                    const v1::RevokeTokenRequest* request,
                                                    v1::RevokeTokenResponse* response) {
  if (absl::Status s = auth_->CheckAdmin(*context); !s.ok()) {
    return FinishUnary(context, "RevokeToken", s);
  }
  absl::StatusOr<bool> known =
      engine_->tokens().Revoke(request->token_id(), request->even_if_unknown(), WallClockNow());
  if (known.ok()) {
    response->set_known(*known);
    spdlog::info("revoked token {}{}", request->token_id(), *known ? "" : " (issued elsewhere)");
  }
  return FinishUnary(context, "RevokeToken", known.status());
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

grpc::ServerWriteReactor<v1::AgentArchiveChunk>* AdminService::ExportAgent(
    grpc::CallbackServerContext* context, const v1::ExportAgentRequest* request) {
  return new ExportAgentReactor(engine_, request->agent_id(), auth_->CheckAdmin(*context));
}

grpc::ServerReadReactor<v1::AgentArchiveChunk>* AdminService::ImportAgent(
    grpc::CallbackServerContext* context, v1::ImportAgentResponse* response) {
  return new ImportAgentReactor(engine_, response, auth_->CheckAdmin(*context));
}

}  // namespace ella::server
