#include "agent_registry_service.h"

#include <chrono>

#include "ella/server/proto_convert.h"
#include "reactor_util.h"

namespace ella::server {
namespace {

engine::TimeMicros WallClockNow() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

grpc::ServerUnaryReactor* AgentRegistryService::CreateAgent(grpc::CallbackServerContext* context,
                                                            const v1::CreateAgentRequest* request,
                                                            v1::Agent* response) {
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
  absl::StatusOr<engine::AgentInfo> info = engine_->agents().Get(request->agent_id());
  if (info.ok()) ToProto(*info, *response);
  return FinishUnary(context, "GetAgent", info.status());
}

grpc::ServerUnaryReactor* AgentRegistryService::ListAgents(grpc::CallbackServerContext* context,
                                                           const v1::ListAgentsRequest* /*request*/,
                                                           v1::ListAgentsResponse* response) {
  for (const engine::AgentInfo& info : engine_->agents().List()) {
    ToProto(info, *response->add_agents());
  }
  return FinishUnary(context, "ListAgents", absl::OkStatus());
}

grpc::ServerUnaryReactor* AgentRegistryService::DeleteAgent(grpc::CallbackServerContext* context,
                                                            const v1::DeleteAgentRequest* request,
                                                            v1::DeleteAgentResponse* /*response*/) {
  absl::Status status = engine_->agents().Delete(request->agent_id());
  if (status.ok()) spdlog::info("deleted agent \"{}\"", request->agent_id());
  return FinishUnary(context, "DeleteAgent", status);
}

}  // namespace ella::server
