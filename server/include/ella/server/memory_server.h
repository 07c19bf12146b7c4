#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "ella/server/server_config.h"

namespace grpc {
class Channel;
class Server;
}  // namespace grpc

namespace ella::server {

class AdminService;
class AgentRegistryService;
class Authorizer;
class CallsInFlight;
class EpisodicMemoryService;
class SemanticMemoryService;
class SpatialMemoryService;

/// ella-memory-server as an object: the engine plus the gRPC services over it, also health
/// checking and reflection. Tests run it in-process on an ephemeral loopback port.
class MemoryServer {
 public:
  /// Opens the engine and starts serving; fails if the data directory or the address is unusable.
  static absl::StatusOr<std::unique_ptr<MemoryServer>> Start(const ServerConfig& config);
  ~MemoryServer();  ///< shuts down (if not yet) and closes the engine

  int port() const { return port_; }
  /// The engine behind the services, for in-process callers (benchmarks, embedding hosts).
  engine::Engine& engine() { return *engine_; }
  /// "host:port" with the port actually bound.
  std::string address() const;
  /// A channel into this server without sockets (same handlers, same checks): for fuzzing.
  std::shared_ptr<grpc::Channel> InProcessChannel();

  /// Lets calls in flight finish until `grace` passes (then cancels them), stops serving at
  /// once when none is running (idle client connections do not hold it), and syncs the
  /// engine. Idempotent.
  void Shutdown(std::chrono::milliseconds grace = std::chrono::seconds(5));
  /// Blocks until Shutdown has been called.
  void Wait();

 private:
  MemoryServer() = default;

  /// Creates the first admin token when auth is on and none exists.
  absl::Status BootstrapAdminToken();

  ServerConfig config_;
  std::unique_ptr<engine::Engine> engine_;
  std::unique_ptr<Authorizer> auth_;
  std::unique_ptr<AdminService> admin_service_;
  std::unique_ptr<AgentRegistryService> agents_service_;
  std::unique_ptr<EpisodicMemoryService> episodic_service_;
  std::unique_ptr<SemanticMemoryService> semantic_service_;
  std::unique_ptr<SpatialMemoryService> spatial_service_;
  std::unique_ptr<CallsInFlight> calls_;  ///< before server_: its interceptors point here
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  bool shut_down_ = false;
};

}  // namespace ella::server
