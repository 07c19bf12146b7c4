#include "ella/server/memory_server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "agent_registry_service.h"
#include "episodic_memory_service.h"

namespace ella::server {
namespace {

bool IsLoopback(const std::string& listen) {
  for (const char* prefix : {"127.", "localhost:", "[::1]:", "unix:"}) {
    if (listen.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

}  // namespace

absl::StatusOr<std::unique_ptr<MemoryServer>> MemoryServer::Start(const ServerConfig& config) {
  std::unique_ptr<MemoryServer> server(new MemoryServer());
  server->config_ = config;
  absl::StatusOr<std::unique_ptr<engine::Engine>> engine = engine::Engine::Open(config.engine);
  if (!engine.ok()) return engine.status();
  server->engine_ = *std::move(engine);
  server->agents_service_ = std::make_unique<AgentRegistryService>(server->engine_.get());
  server->episodic_service_ = std::make_unique<EpisodicMemoryService>(server->engine_.get());

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  // No authentication or TLS yet: anything that can reach the port can read every agent.
  if (!IsLoopback(config.listen)) {
    spdlog::warn(
        "listening on {} without authentication: every agent's memory is readable by "
        "anyone who can reach it; prefer 127.0.0.1",
        config.listen);
  }
  builder.AddListeningPort(config.listen, grpc::InsecureServerCredentials(), &server->port_);
  const int max_bytes = static_cast<int>(std::min<size_t>(config.max_message_bytes, INT32_MAX));
  builder.SetMaxReceiveMessageSize(max_bytes);
  builder.SetMaxSendMessageSize(max_bytes);
  builder.RegisterService(server->agents_service_.get());
  builder.RegisterService(server->episodic_service_.get());
  server->server_ = builder.BuildAndStart();
  if (server->server_ == nullptr || server->port_ == 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", config.listen, " (address in use or invalid?)"));
  }
  server->server_->GetHealthCheckService()->SetServingStatus(true);
  return server;
}

MemoryServer::~MemoryServer() { Shutdown(); }

std::string MemoryServer::address() const {
  const size_t colon = config_.listen.rfind(':');
  const std::string host =
      colon == std::string::npos ? config_.listen : config_.listen.substr(0, colon);
  return absl::StrCat(host, ":", port_);
}

void MemoryServer::Shutdown(std::chrono::milliseconds grace) {
  if (shut_down_) return;
  shut_down_ = true;
  if (server_ != nullptr) {
    server_->GetHealthCheckService()->SetServingStatus(false);
    server_->Shutdown(std::chrono::system_clock::now() + grace);
  }
  if (engine_ != nullptr) {
    if (absl::Status s = engine_->Flush(); !s.ok()) {
      spdlog::error("closing the engine: {}", s.ToString());
    }
  }
}

void MemoryServer::Wait() {
  if (server_ != nullptr) server_->Wait();
}

}  // namespace ella::server
