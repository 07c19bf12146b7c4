#include "ella/client/memory_client.h"

#include <grpcpp/grpcpp.h>

#include <fstream>
#include <sstream>

#include "ella/base/status_macros.h"

namespace ella::client {
namespace {

absl::StatusOr<std::string> ReadPem(const std::string& path, const char* field) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::InvalidArgumentError(std::string(field) + ": cannot read " + path);
  std::stringstream contents;
  contents << in.rdbuf();
  return contents.str();
}

absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> Credentials(const ClientConfig& c) {
  if (!c.tls) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions options;
  if (!c.tls_ca_file.empty()) {
    ASSIGN_OR_RETURN(std::string ca, ReadPem(c.tls_ca_file, "tls_ca_file"));
    options.pem_root_certs = ca;
  }
  if (c.tls_client_cert_file.empty() != c.tls_client_key_file.empty()) {
    return absl::InvalidArgumentError(
        "tls_client_cert_file and tls_client_key_file: both or neither");
  }
  if (!c.tls_client_cert_file.empty()) {
    ASSIGN_OR_RETURN(std::string cert, ReadPem(c.tls_client_cert_file, "tls_client_cert_file"));
    ASSIGN_OR_RETURN(std::string key, ReadPem(c.tls_client_key_file, "tls_client_key_file"));
    options.pem_cert_chain = cert;
    options.pem_private_key = key;
  }
  return grpc::SslCredentials(options);
}

}  // namespace

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  // grpc::StatusCode and absl::StatusCode share the canonical code numbers.
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
}

MemoryClient::MemoryClient(const ClientConfig& config) : config_(config) {
  grpc::ChannelArguments args;
  const int max_bytes = static_cast<int>(std::min<size_t>(config.max_message_bytes, INT32_MAX));
  args.SetMaxReceiveMessageSize(max_bytes);
  args.SetMaxSendMessageSize(max_bytes);
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials = Credentials(config);
  if (!credentials.ok()) {
    setup_ = credentials.status();
    credentials = grpc::InsecureChannelCredentials();  // never used: every call fails first
  }
  channel_ = grpc::CreateCustomChannel(config.target, *credentials, args);
  agents_ = v1::AgentRegistry::NewStub(channel_);
  episodic_ = v1::EpisodicMemory::NewStub(channel_);
  admin_ = v1::Admin::NewStub(channel_);
  health_ = grpc::health::v1::Health::NewStub(channel_);
  semantic_ = v1::SemanticMemory::NewStub(channel_);
  spatial_ = v1::SpatialMemory::NewStub(channel_);
}

std::string AgentHeaderValue(std::string_view agent_id) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string value;
  for (unsigned char c : agent_id) {
    if (c >= 0x20 && c < 0x7F && c != '%') {
      value.push_back(static_cast<char>(c));
    } else {
      value += {'%', kHex[c >> 4], kHex[c & 0xF]};
    }
  }
  return value;
}

void MemoryClient::PrepareContext(grpc::ClientContext& context, std::string_view agent_id) const {
  context.set_deadline(std::chrono::system_clock::now() + config_.deadline);
  if (!config_.token.empty()) context.AddMetadata("authorization", "Bearer " + config_.token);
  if (!agent_id.empty()) context.AddMetadata(kAgentHeader, AgentHeaderValue(agent_id));
}

absl::Status MemoryClient::WaitForReady(std::chrono::milliseconds timeout) {
  if (channel_->WaitForConnected(std::chrono::system_clock::now() + timeout)) {
    return absl::OkStatus();
  }
  return absl::UnavailableError("cannot connect to " + config_.target);
}

absl::StatusOr<bool> MemoryClient::CheckHealth() {
  ASSIGN_OR_RETURN(grpc::health::v1::HealthCheckResponse response,
                   Unary(*health_, &grpc::health::v1::Health::Stub::Check,
                         grpc::health::v1::HealthCheckRequest()));
  return response.status() == grpc::health::v1::HealthCheckResponse::SERVING;
}

template <typename Stub, typename Request, typename Response>
absl::StatusOr<Response> MemoryClient::Unary(
    Stub& stub, grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&, Response*),
    const Request& request) const {
  if (!setup_.ok()) return setup_;
  grpc::ClientContext context;
  if constexpr (requires { request.agent_id(); }) {
    PrepareContext(context, request.agent_id());
  } else {
    PrepareContext(context);
  }
  Response response;
  RETURN_IF_ERROR(FromGrpcStatus((stub.*method)(&context, request, &response)));
  return response;
}

absl::StatusOr<v1::Agent> MemoryClient::CreateAgent(const v1::CreateAgentRequest& request) {
  return Unary(*agents_, &v1::AgentRegistry::Stub::CreateAgent, request);
}

absl::StatusOr<v1::Agent> MemoryClient::GetAgent(const v1::GetAgentRequest& request) {
  return Unary(*agents_, &v1::AgentRegistry::Stub::GetAgent, request);
}

absl::StatusOr<v1::ListAgentsResponse> MemoryClient::ListAgents(
    const v1::ListAgentsRequest& request) {
  return Unary(*agents_, &v1::AgentRegistry::Stub::ListAgents, request);
}

absl::StatusOr<v1::DeleteAgentResponse> MemoryClient::DeleteAgent(
    const v1::DeleteAgentRequest& request) {
  return Unary(*agents_, &v1::AgentRegistry::Stub::DeleteAgent, request);
}

absl::StatusOr<v1::AddEventsResponse> MemoryClient::AddEvents(const v1::AddEventsRequest& request) {
  return Unary(*episodic_, &v1::EpisodicMemory::Stub::AddEvents, request);
}

absl::StatusOr<v1::Event> MemoryClient::GetEvent(const v1::GetEventRequest& request) {
  return Unary(*episodic_, &v1::EpisodicMemory::Stub::GetEvent, request);
}

absl::Status MemoryClient::ListEvents(const v1::ListEventsRequest& request,
                                      const std::function<bool(const v1::Event&)>& on_event) {
  if (!setup_.ok()) return setup_;
  grpc::ClientContext context;
  PrepareContext(context, request.agent_id());
  std::unique_ptr<grpc::ClientReader<v1::Event>> reader = episodic_->ListEvents(&context, request);
  v1::Event event;
  bool stopped = false;
  while (reader->Read(&event)) {
    if (!on_event(event)) {
      stopped = true;
      context.TryCancel();
      break;
    }
  }
  const grpc::Status status = reader->Finish();
  if (stopped && status.error_code() == grpc::StatusCode::CANCELLED) {
    return absl::OkStatus();  // stopped by the caller
  }
  return FromGrpcStatus(status);
}

absl::StatusOr<std::vector<v1::Event>> MemoryClient::ListEvents(
    const v1::ListEventsRequest& request) {
  std::vector<v1::Event> events;
  RETURN_IF_ERROR(ListEvents(request, [&](const v1::Event& event) {
    events.push_back(event);
    return true;
  }));
  return events;
}

absl::StatusOr<v1::DeleteEventsResponse> MemoryClient::DeleteEvents(
    const v1::DeleteEventsRequest& request) {
  return Unary(*episodic_, &v1::EpisodicMemory::Stub::DeleteEvents, request);
}

absl::StatusOr<v1::RetrieveResponse> MemoryClient::Retrieve(const v1::RetrieveRequest& request) {
  return Unary(*episodic_, &v1::EpisodicMemory::Stub::Retrieve, request);
}

}  // namespace ella::client

namespace ella::client {

absl::StatusOr<v1::CreateTokenResponse> MemoryClient::CreateToken(
    const v1::CreateTokenRequest& request) {
  return Unary(*admin_, &v1::Admin::Stub::CreateToken, request);
}

absl::StatusOr<v1::ListTokensResponse> MemoryClient::ListTokens(
    const v1::ListTokensRequest& request) {
  return Unary(*admin_, &v1::Admin::Stub::ListTokens, request);
}

absl::StatusOr<v1::RevokeTokenResponse> MemoryClient::RevokeToken(
    const v1::RevokeTokenRequest& request) {
  return Unary(*admin_, &v1::Admin::Stub::RevokeToken, request);
}

absl::StatusOr<v1::CheckpointResponse> MemoryClient::Checkpoint(
    const v1::CheckpointRequest& request) {
  return Unary(*admin_, &v1::Admin::Stub::Checkpoint, request);
}

absl::Status MemoryClient::ExportAgent(
    const std::string& agent_id, const std::function<absl::Status(const std::string&)>& on_chunk) {
  if (!setup_.ok()) return setup_;
  grpc::ClientContext context;
  PrepareContext(context, agent_id);
  v1::ExportAgentRequest request;
  request.set_agent_id(agent_id);
  std::unique_ptr<grpc::ClientReader<v1::AgentArchiveChunk>> reader =
      admin_->ExportAgent(&context, request);
  v1::AgentArchiveChunk chunk;
  absl::Status failure;
  while (reader->Read(&chunk)) {
    failure = on_chunk(chunk.data());
    if (!failure.ok()) {
      context.TryCancel();
      break;
    }
  }
  const grpc::Status status = reader->Finish();
  return failure.ok() ? FromGrpcStatus(status) : failure;
}

namespace {

/// The agent an archive's first bytes name (README, "Moving an agent": magic, two versions,
/// then the agent record's family, key size and value size, and its key, the agent id);
/// empty when they do not hold it.
std::string_view ArchiveAgentId(std::string_view bytes) {
  constexpr size_t kKeyAt = 8 + 4 + 4 + 1 + 4 + 4;
  if (bytes.size() < kKeyAt || bytes.substr(0, 8) != "ELLAAGT1") return {};
  uint32_t key_bytes = 0;
  for (size_t i = 0; i < 4; ++i) {
    key_bytes |= uint32_t{static_cast<uint8_t>(bytes[8 + 4 + 4 + 1 + i])} << (8 * i);
  }
  if (bytes.size() < kKeyAt + key_bytes) return {};
  return bytes.substr(kKeyAt, key_bytes);
}

}  // namespace

absl::StatusOr<v1::ImportAgentResponse> MemoryClient::ImportAgent(
    bool replace, const std::function<absl::StatusOr<bool>(std::string&)>& next_chunk) {
  if (!setup_.ok()) return setup_;
  v1::AgentArchiveChunk chunk;
  chunk.set_replace(replace);
  // The first piece is read before the call starts: it names the agent a proxy routes by.
  ASSIGN_OR_RETURN(bool more, next_chunk(*chunk.mutable_data()));
  grpc::ClientContext context;
  PrepareContext(context, ArchiveAgentId(chunk.data()));
  v1::ImportAgentResponse response;
  std::unique_ptr<grpc::ClientWriter<v1::AgentArchiveChunk>> writer =
      admin_->ImportAgent(&context, &response);
  absl::Status failure;
  while (more) {
    // A failed write means the server has answered already: Finish below says why.
    if (!writer->Write(chunk)) break;
    chunk.clear_replace();
    absl::StatusOr<bool> next = next_chunk(*chunk.mutable_data());
    if (!next.ok()) {
      failure = next.status();
      context.TryCancel();
      break;
    }
    more = *next;
  }
  writer->WritesDone();
  const grpc::Status status = writer->Finish();
  if (!failure.ok()) return failure;
  RETURN_IF_ERROR(FromGrpcStatus(status));
  return response;
}

absl::StatusOr<v1::UpsertNodesResponse> MemoryClient::UpsertNodes(
    const v1::UpsertNodesRequest& request) {
  return Unary(*semantic_, &v1::SemanticMemory::Stub::UpsertNodes, request);
}

absl::StatusOr<v1::GetNodeResponse> MemoryClient::GetNode(const v1::GetNodeRequest& request) {
  return Unary(*semantic_, &v1::SemanticMemory::Stub::GetNode, request);
}

absl::StatusOr<v1::ListNodesResponse> MemoryClient::ListNodes(const v1::ListNodesRequest& request) {
  return Unary(*semantic_, &v1::SemanticMemory::Stub::ListNodes, request);
}

absl::StatusOr<v1::DeleteNodeResponse> MemoryClient::DeleteNode(
    const v1::DeleteNodeRequest& request) {
  return Unary(*semantic_, &v1::SemanticMemory::Stub::DeleteNode, request);
}

absl::StatusOr<v1::DeclarePredicatesResponse> MemoryClient::DeclarePredicates(
    const v1::DeclarePredicatesRequest& request) {
  return Unary(*semantic_, &v1::SemanticMemory::Stub::DeclarePredicates, request);
}

absl::StatusOr<v1::AddKnowledgeResponse> MemoryClient::AddKnowledge(
    const v1::AddKnowledgeRequest& request) {
  return Unary(*semantic_, &v1::SemanticMemory::Stub::AddKnowledge, request);
}

absl::StatusOr<v1::QueryKnowledgeResponse> MemoryClient::QueryKnowledge(
    const v1::QueryKnowledgeRequest& request) {
  return Unary(*semantic_, &v1::SemanticMemory::Stub::QueryKnowledge, request);
}

absl::StatusOr<v1::NeighborsResponse> MemoryClient::Neighbors(const v1::NeighborsRequest& request) {
  return Unary(*semantic_, &v1::SemanticMemory::Stub::Neighbors, request);
}

absl::StatusOr<v1::MultiHopResponse> MemoryClient::MultiHop(const v1::MultiHopRequest& request) {
  return Unary(*semantic_, &v1::SemanticMemory::Stub::MultiHop, request);
}

absl::StatusOr<v1::HistoryResponse> MemoryClient::History(const v1::HistoryRequest& request) {
  return Unary(*semantic_, &v1::SemanticMemory::Stub::History, request);
}

absl::StatusOr<v1::ImportSeedKnowledgeResponse> MemoryClient::ImportSeedKnowledge(
    const v1::ImportSeedKnowledgeRequest& request) {
  return Unary(*semantic_, &v1::SemanticMemory::Stub::ImportSeedKnowledge, request);
}

absl::StatusOr<v1::ContextResponse> MemoryClient::Context(const v1::ContextRequest& request) {
  return Unary(*semantic_, &v1::SemanticMemory::Stub::Context, request);
}

absl::StatusOr<v1::IntegrateVoxelsResponse> MemoryClient::IntegrateVoxels(
    const v1::IntegrateVoxelsRequest& request) {
  return Unary(*spatial_, &v1::SpatialMemory::Stub::IntegrateVoxels, request);
}

absl::StatusOr<v1::ObserveObjectsResponse> MemoryClient::ObserveObjects(
    const v1::ObserveObjectsRequest& request) {
  return Unary(*spatial_, &v1::SpatialMemory::Stub::ObserveObjects, request);
}

absl::StatusOr<v1::ListPlacesResponse> MemoryClient::ListPlaces(
    const v1::ListPlacesRequest& request) {
  return Unary(*spatial_, &v1::SpatialMemory::Stub::ListPlaces, request);
}

absl::StatusOr<v1::GetOccupancyMapResponse> MemoryClient::GetOccupancyMap(
    const v1::GetOccupancyMapRequest& request) {
  return Unary(*spatial_, &v1::SpatialMemory::Stub::GetOccupancyMap, request);
}

absl::StatusOr<v1::PlanPathResponse> MemoryClient::PlanPath(const v1::PlanPathRequest& request) {
  return Unary(*spatial_, &v1::SpatialMemory::Stub::PlanPath, request);
}

absl::StatusOr<v1::GetObjectResponse> MemoryClient::GetObject(const v1::GetObjectRequest& request) {
  return Unary(*spatial_, &v1::SpatialMemory::Stub::GetObject, request);
}

absl::StatusOr<v1::ListObjectsResponse> MemoryClient::ListObjects(
    const v1::ListObjectsRequest& request) {
  return Unary(*spatial_, &v1::SpatialMemory::Stub::ListObjects, request);
}

absl::StatusOr<v1::GetRegionsResponse> MemoryClient::GetRegions(
    const v1::GetRegionsRequest& request) {
  return Unary(*spatial_, &v1::SpatialMemory::Stub::GetRegions, request);
}

// ---- Shortcuts.

absl::StatusOr<v1::Agent> MemoryClient::GetAgent(const std::string& agent_id) {
  v1::GetAgentRequest request;
  request.set_agent_id(agent_id);
  return GetAgent(request);
}

absl::StatusOr<std::vector<v1::Agent>> MemoryClient::ListAgents() {
  ASSIGN_OR_RETURN(v1::ListAgentsResponse response, ListAgents(v1::ListAgentsRequest()));
  return std::vector<v1::Agent>(response.agents().begin(), response.agents().end());
}

absl::Status MemoryClient::DeleteAgent(const std::string& agent_id) {
  v1::DeleteAgentRequest request;
  request.set_agent_id(agent_id);
  return DeleteAgent(request).status();
}

absl::StatusOr<std::vector<uint64_t>> MemoryClient::AddEvents(const std::string& agent_id,
                                                              std::vector<v1::Event> events) {
  v1::AddEventsRequest request;
  request.set_agent_id(agent_id);
  for (v1::Event& event : events) *request.add_events() = std::move(event);
  ASSIGN_OR_RETURN(v1::AddEventsResponse response, AddEvents(request));
  return std::vector<uint64_t>(response.event_ids().begin(), response.event_ids().end());
}

absl::StatusOr<v1::Event> MemoryClient::GetEvent(const std::string& agent_id, uint64_t event_id) {
  v1::GetEventRequest request;
  request.set_agent_id(agent_id);
  request.set_event_id(event_id);
  return GetEvent(request);
}

absl::StatusOr<uint64_t> MemoryClient::DeleteEvents(const std::string& agent_id,
                                                    const std::vector<uint64_t>& event_ids) {
  v1::DeleteEventsRequest request;
  request.set_agent_id(agent_id);
  request.mutable_event_ids()->Add(event_ids.begin(), event_ids.end());
  ASSIGN_OR_RETURN(v1::DeleteEventsResponse response, DeleteEvents(request));
  return response.deleted();
}

absl::StatusOr<std::vector<v1::AccessToken>> MemoryClient::ListTokens() {
  ASSIGN_OR_RETURN(v1::ListTokensResponse response, ListTokens(v1::ListTokensRequest()));
  return std::vector<v1::AccessToken>(response.tokens().begin(), response.tokens().end());
}

absl::Status MemoryClient::RevokeToken(const std::string& token_id) {
  v1::RevokeTokenRequest request;
  request.set_token_id(token_id);
  return RevokeToken(request).status();
}

absl::StatusOr<v1::CheckpointResponse> MemoryClient::Checkpoint(const std::string& out_dir) {
  v1::CheckpointRequest request;
  request.set_out_dir(out_dir);
  return Checkpoint(request);
}

}  // namespace ella::client
