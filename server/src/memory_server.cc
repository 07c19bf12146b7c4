#include "ella/server/memory_server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <cctype>
#include <chrono>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "admin_service.h"
#include "agent_registry_service.h"
#include "authorizer.h"
#include "calls_in_flight.h"
#include "ella/base/file.h"
#include "ella/base/status_macros.h"
#include "episodic_memory_service.h"
#include "reactor_util.h"
#include "semantic_memory_service.h"
#include "spatial_memory_service.h"

namespace ella::server {
namespace {

bool IsLoopback(const std::string& listen) {
  for (const char* prefix : {"127.", "localhost:", "[::1]:", "unix:"}) {
    if (listen.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

absl::StatusOr<std::string> ReadFile(const std::string& path, absl::string_view flag) {
  absl::StatusOr<std::string> contents = ella::ReadFile(path);
  if (!contents.ok())
    return absl::InvalidArgumentError(absl::StrCat(flag, ": ", contents.status().message()));
  return contents;
}

/// The token signing key from its file, trailing whitespace (a newline) removed.
absl::StatusOr<std::string> ReadSigningKey(const std::string& path) {
  ASSIGN_OR_RETURN(std::string key, ReadFile(path, "token_signing_key_file"));
  while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
  struct stat info {};
  if (stat(path.c_str(), &info) == 0 && (info.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    spdlog::warn("{} is readable by other users; whoever reads it can mint tokens (chmod 600)",
                 path);
  }
  return key;
}

/// TLS credentials from the configured PEM files, or insecure ones when none are set.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> Credentials(const ServerConfig& config) {
  if (config.tls_cert_file.empty() != config.tls_key_file.empty()) {
    return absl::InvalidArgumentError("tls_cert and tls_key: set both or neither");
  }
  if (config.tls_cert_file.empty()) {
    if (!config.tls_client_ca_file.empty()) {
      return absl::InvalidArgumentError("tls_client_ca: needs tls_cert and tls_key");
    }
    return grpc::InsecureServerCredentials();
  }
  ASSIGN_OR_RETURN(std::string cert, ReadFile(config.tls_cert_file, "tls_cert"));
  ASSIGN_OR_RETURN(std::string key, ReadFile(config.tls_key_file, "tls_key"));
  grpc::SslServerCredentialsOptions options(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  options.pem_key_cert_pairs.push_back({key, cert});
  if (!config.tls_client_ca_file.empty()) {
    ASSIGN_OR_RETURN(std::string ca, ReadFile(config.tls_client_ca_file, "tls_client_ca"));
    options.pem_root_certs = ca;
    options.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(options);
}

}  // namespace

absl::Status MemoryServer::BootstrapAdminToken() {
  if (!config_.auth || engine_->tokens().HasAdmin()) return absl::OkStatus();
  const std::string path = config_.admin_token_file.empty()
                               ? absl::StrCat(config_.engine.data_dir, "/admin-token")
                               : config_.admin_token_file;
  ASSIGN_OR_RETURN(auto created, engine_->tokens().Create("bootstrap admin", engine::Role::kAdmin,
                                                          {}, WallClockNow()));
  // Owner-only from the first byte: the file is created with mode 0600.
  const mode_t previous = umask(077);
  std::ofstream out(path, std::ios::trunc);
  out << created.second << "\n";
  out.close();
  umask(previous);
  if (!out) {
    (void)engine_->tokens().Revoke(created.first.token_id, false, WallClockNow());
    return absl::FailedPreconditionError(
        absl::StrCat("admin_token_file: cannot write the first admin token to ", path));
  }
  spdlog::warn("authentication is on and no admin token existed: created {}, secret in {}",
               created.first.token_id, path);
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<MemoryServer>> MemoryServer::Start(const ServerConfig& config) {
  if (!config.auth && !config.allow_unauthenticated_remote && !IsLoopback(config.listen)) {
    return absl::FailedPreconditionError(absl::StrCat(
        "refusing to serve ", config.listen,
        " without authentication: anyone who can reach it could read every agent's memory. "
        "Use --auth (and --tls-cert/--tls-key), listen on 127.0.0.1, or pass "
        "--allow-unauthenticated-remote"));
  }
  ASSIGN_OR_RETURN(std::shared_ptr<grpc::ServerCredentials> credentials, Credentials(config));
  std::unique_ptr<MemoryServer> server(new MemoryServer());
  server->config_ = config;
  server->calls_ = std::make_unique<CallsInFlight>();
  if (!config.token_signing_key_file.empty()) {
    ASSIGN_OR_RETURN(server->config_.engine.token_signing_key,
                     ReadSigningKey(config.token_signing_key_file));
  }
  ASSIGN_OR_RETURN(std::unique_ptr<engine::Engine> engine,
                   engine::Engine::Open(server->config_.engine));
  server->engine_ = std::move(engine);
  RETURN_IF_ERROR(server->BootstrapAdminToken());
  server->auth_ = std::make_unique<Authorizer>(&server->engine_->tokens(), config.auth);
  server->agents_service_ =
      std::make_unique<AgentRegistryService>(server->engine_.get(), server->auth_.get());
  server->episodic_service_ =
      std::make_unique<EpisodicMemoryService>(server->engine_.get(), server->auth_.get());
  server->semantic_service_ =
      std::make_unique<SemanticMemoryService>(server->engine_.get(), server->auth_.get());
  server->spatial_service_ =
      std::make_unique<SpatialMemoryService>(server->engine_.get(), server->auth_.get());
  server->admin_service_ =
      std::make_unique<AdminService>(server->engine_.get(), server->auth_.get());

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  if (!config.auth && !IsLoopback(config.listen)) {
    spdlog::warn(
        "listening on {} without authentication (--allow-unauthenticated-remote): every "
        "agent's memory is readable by anyone who can reach it",
        config.listen);
  }
  // gRPC sets SO_REUSEPORT on Linux by default, so a second server on a taken port would start
  // and silently share its calls with the first: own the port, or fail to start.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddListeningPort(config.listen, credentials, &server->port_);
  const int max_bytes = static_cast<int>(std::min<size_t>(config.max_message_bytes, INT32_MAX));
  builder.SetMaxReceiveMessageSize(max_bytes);
  builder.SetMaxSendMessageSize(max_bytes);
  builder.RegisterService(server->agents_service_.get());
  builder.RegisterService(server->episodic_service_.get());
  builder.RegisterService(server->semantic_service_.get());
  builder.RegisterService(server->spatial_service_.get());
  builder.RegisterService(server->admin_service_.get());
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(server->calls_->InterceptorFactory());
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  server->server_ = builder.BuildAndStart();
  if (server->server_ == nullptr || server->port_ == 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", config.listen,
                     ": the port is taken by another process or the address is invalid; pick "
                     "another --listen"));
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

std::shared_ptr<grpc::Channel> MemoryServer::InProcessChannel() {
  grpc::ChannelArguments args;
  const int max_bytes = static_cast<int>(std::min<size_t>(config_.max_message_bytes, INT32_MAX));
  args.SetMaxReceiveMessageSize(max_bytes);
  args.SetMaxSendMessageSize(max_bytes);
  return server_->InProcessChannel(args);
}

void MemoryServer::Shutdown(std::chrono::milliseconds grace) {
  if (shut_down_) return;
  shut_down_ = true;
  if (server_ != nullptr) {
    server_->GetHealthCheckService()->SetServingStatus(false);
    // gRPC's own deadline would also wait for idle client connections to close; only the
    // calls still running deserve the grace. Those still running after it are cancelled.
    if (const uint64_t running = calls_->WaitUntilIdle(grace); running > 0) {
      spdlog::warn("shutting down with {} calls still running after {} ms; cancelling them",
                   running, grace.count());
    }
    server_->Shutdown(std::chrono::system_clock::now());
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
