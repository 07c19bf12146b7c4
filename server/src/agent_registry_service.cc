#include "agent_registry_service.h"

#include "ella/server/proto_convert.h"
#include "reactor_util.h"

namespace ella::server {

grpc::ServerUnaryReactor* AgentRegistryService::CreateAgent(grpc::CallbackServerContext* context,
                                                            const v1::CreateAgentRequest* request,
                                                            v1::Agent* response) {
  if (absl::Status s = auth_->CheckAdmin(*context); !s.ok()) {
    return FinishUnary(context, "CreateAgent", s);
  }
  absl::StatusOr<engine::AgentInfo> info =
      engine_->agents().Create(FromProto(*request), WallClockNow());
  if (info.ok()) {
    ToProto(*info, *response);
    spdlog::info("created agent \"{}\"", info->agent_id);
  }
  return FinishUnary(context, "CreateAgent", info.status());
}

grpc::ServerUnaryReactor* AgentRegistryService::GetAgent(grpc::CallbackServerContext* context,
                                                         const v1::GetAgentRequest* request,
                                                         v1::Agent* response) {
  if (absl::Status s = auth_->CheckAgent(*context, request->agent_id(), false); !s.ok()) {
    return FinishUnary(context, "GetAgent", s);
  }
  absl::StatusOr<engine::AgentInfo> info = engine_->agents().Get(request->agent_id());
  if (info.ok()) ToProto(*info, *response);
  return FinishUnary(context, "GetAgent", info.status());
}

grpc::ServerUnaryReactor* AgentRegistryService::ListAgents(grpc::CallbackServerContext* context,
                                                           const v1::ListAgentsRequest* /*request*/,
                                                           v1::ListAgentsResponse* response) {
  absl::StatusOr<std::optional<engine::AccessToken>> caller = auth_->Caller(*context);
  if (!caller.ok()) return FinishUnary(context, "ListAgents", caller.status());
  for (const engine::AgentInfo& info : engine_->agents().List()) {
    // Each caller sees only the agents its token reaches.
    if (caller->has_value() && !engine::CanSeeAgent(**caller, info.agent_id)) continue;
    ToProto(info, *response->add_agents());
  }
  return FinishUnary(context, "ListAgents", absl::OkStatus());
}

grpc::ServerUnaryReactor* AgentRegistryService::DeleteAgent(grpc::CallbackServerContext* context,
                                                            const v1::DeleteAgentRequest* request,
                                                            v1::DeleteAgentResponse* /*response*/) {
  if (absl::Status s = auth_->CheckAdmin(*context); !s.ok()) {
    return FinishUnary(context, "DeleteAgent", s);
  }
  absl::Status status = engine_->agents().Delete(request->agent_id());
  if (status.ok()) spdlog::info("deleted agent \"{}\"", request->agent_id());
  return FinishUnary(context, "DeleteAgent", status);
}

}  // namespace ella::server
