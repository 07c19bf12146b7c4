#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ella/memory/v1/admin.grpc.pb.h"
#include "ella/memory/v1/agent_registry.grpc.pb.h"
#include "ella/memory/v1/episodic_memory.grpc.pb.h"
#include "ella/memory/v1/semantic_memory.grpc.pb.h"
#include "ella/memory/v1/spatial_memory.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace ella::client {

namespace v1 = ::ella::memory::v1;

/// Sent with every call about one agent, so that a proxy in front of several servers can route
/// by it (README, "Sharding by agent"): the agent id, with every byte outside printable ASCII,
/// and '%', percent-encoded. Clients in other languages send the same metadata.
inline constexpr char kAgentHeader[] = "x-ella-agent";
std::string AgentHeaderValue(std::string_view agent_id);

struct ClientConfig {
  std::string target = "127.0.0.1:50051";     ///< server address, any gRPC target syntax
  std::chrono::milliseconds deadline{10000};  ///< per call; a stream's deadline covers it all
  size_t max_message_bytes = 64u << 20;       ///< largest message received or sent
  std::string token;        ///< bearer token secret sent with every call; empty: none
  bool tls = false;         ///< TLS, verified against tls_ca_file (or the system's roots)
  std::string tls_ca_file;  ///< PEM CA certificates of the server
  std::string tls_client_cert_file, tls_client_key_file;  ///< PEM, for client-certificate servers
};

/// Typed C++ access to ella-memory-server. Thread-safe; one instance per process is enough.
/// Every call returns the server's status: NOT_FOUND, INVALID_ARGUMENT naming the field, ...
class MemoryClient {
 public:
  /// A channel that cannot be set up (an unreadable TLS file) fails every call with its reason.
  explicit MemoryClient(const ClientConfig& config);

  /// Waits until the channel is connected, at most `timeout`.
  absl::Status WaitForReady(std::chrono::milliseconds timeout);
  /// The server's grpc.health.v1 status: true while it serves, false once it is draining.
  /// Needs no token.
  absl::StatusOr<bool> CheckHealth();

  // Every RPC has one method that takes its request message and returns its response message,
  // as the .proto files declare them (ListEvents streams). The registry, episodic and admin
  // calls that need only ids also have a shortcut with plain arguments, listed after them.

  // Agents (the AgentRegistry service in agent_registry.proto).
  absl::StatusOr<v1::Agent> CreateAgent(const v1::CreateAgentRequest& request);
  absl::StatusOr<v1::Agent> GetAgent(const v1::GetAgentRequest& request);
  absl::StatusOr<v1::ListAgentsResponse> ListAgents(const v1::ListAgentsRequest& request);
  absl::StatusOr<v1::DeleteAgentResponse> DeleteAgent(const v1::DeleteAgentRequest& request);

  // Episodic memory (the EpisodicMemory service in episodic_memory.proto).
  /// Stores the events atomically; the response has their ids in order.
  absl::StatusOr<v1::AddEventsResponse> AddEvents(const v1::AddEventsRequest& request);
  /// The full event (vectors and image included).
  absl::StatusOr<v1::Event> GetEvent(const v1::GetEventRequest& request);
  /// Streams events in creation order into `on_event`; returning false stops the stream early.
  absl::Status ListEvents(const v1::ListEventsRequest& request,
                          const std::function<bool(const v1::Event&)>& on_event);
  /// All matching events in memory; prefer the streaming form for large memories.
  absl::StatusOr<std::vector<v1::Event>> ListEvents(const v1::ListEventsRequest& request);
  /// All or nothing: NOT_FOUND, deleting none, if any id does not exist; the response counts
  /// the distinct ids deleted.
  absl::StatusOr<v1::DeleteEventsResponse> DeleteEvents(const v1::DeleteEventsRequest& request);
  absl::StatusOr<v1::RetrieveResponse> Retrieve(const v1::RetrieveRequest& request);

  // Semantic memory (see the SemanticMemory service in semantic_memory.proto).
  absl::StatusOr<v1::UpsertNodesResponse> UpsertNodes(const v1::UpsertNodesRequest& request);
  absl::StatusOr<v1::GetNodeResponse> GetNode(const v1::GetNodeRequest& request);
  absl::StatusOr<v1::ListNodesResponse> ListNodes(const v1::ListNodesRequest& request);
  absl::StatusOr<v1::DeleteNodeResponse> DeleteNode(const v1::DeleteNodeRequest& request);
  absl::StatusOr<v1::DeclarePredicatesResponse> DeclarePredicates(
      const v1::DeclarePredicatesRequest& request);
  absl::StatusOr<v1::AddKnowledgeResponse> AddKnowledge(const v1::AddKnowledgeRequest& request);
  absl::StatusOr<v1::QueryKnowledgeResponse> QueryKnowledge(
      const v1::QueryKnowledgeRequest& request);
  absl::StatusOr<v1::NeighborsResponse> Neighbors(const v1::NeighborsRequest& request);
  absl::StatusOr<v1::MultiHopResponse> MultiHop(const v1::MultiHopRequest& request);
  absl::StatusOr<v1::HistoryResponse> History(const v1::HistoryRequest& request);
  absl::StatusOr<v1::ImportSeedKnowledgeResponse> ImportSeedKnowledge(
      const v1::ImportSeedKnowledgeRequest& request);
  absl::StatusOr<v1::ContextResponse> Context(const v1::ContextRequest& request);

  // Spatial memory (see the SpatialMemory service in spatial_memory.proto).
  absl::StatusOr<v1::IntegrateVoxelsResponse> IntegrateVoxels(
      const v1::IntegrateVoxelsRequest& request);
  absl::StatusOr<v1::ObserveObjectsResponse> ObserveObjects(
      const v1::ObserveObjectsRequest& request);
  absl::StatusOr<v1::ListPlacesResponse> ListPlaces(const v1::ListPlacesRequest& request);
  absl::StatusOr<v1::GetOccupancyMapResponse> GetOccupancyMap(
      const v1::GetOccupancyMapRequest& request);
  absl::StatusOr<v1::PlanPathResponse> PlanPath(const v1::PlanPathRequest& request);
  absl::StatusOr<v1::GetObjectResponse> GetObject(const v1::GetObjectRequest& request);
  absl::StatusOr<v1::ListObjectsResponse> ListObjects(const v1::ListObjectsRequest& request);
  absl::StatusOr<v1::GetRegionsResponse> GetRegions(const v1::GetRegionsRequest& request);

  // Administration (the Admin service in admin.proto; admin tokens only).
  absl::StatusOr<v1::CreateTokenResponse> CreateToken(const v1::CreateTokenRequest& request);
  absl::StatusOr<v1::ListTokensResponse> ListTokens(const v1::ListTokensRequest& request);
  absl::StatusOr<v1::RevokeTokenResponse> RevokeToken(const v1::RevokeTokenRequest& request);
  absl::StatusOr<v1::CheckpointResponse> Checkpoint(const v1::CheckpointRequest& request);
  /// Streams the agent's archive into `on_chunk` piece by piece (ExportAgent); an error from
  /// `on_chunk` cancels the call and is returned. The client's deadline covers the whole stream.
  absl::Status ExportAgent(const std::string& agent_id,
                           const std::function<absl::Status(const std::string&)>& on_chunk);
  /// Streams an archive into ImportAgent: `next_chunk` fills its argument with the next piece
  /// and returns false at the end (an error cancels the call and is returned).
  absl::StatusOr<v1::ImportAgentResponse> ImportAgent(
      bool replace, const std::function<absl::StatusOr<bool>(std::string&)>& next_chunk);

  // Shortcuts: the same calls with plain arguments, unwrapped results.
  absl::StatusOr<v1::Agent> GetAgent(const std::string& agent_id);
  absl::StatusOr<std::vector<v1::Agent>> ListAgents();
  absl::Status DeleteAgent(const std::string& agent_id);
  /// The assigned ids, in input order.
  absl::StatusOr<std::vector<uint64_t>> AddEvents(const std::string& agent_id,
                                                  std::vector<v1::Event> events);
  absl::StatusOr<v1::Event> GetEvent(const std::string& agent_id, uint64_t event_id);
  /// How many distinct ids were deleted (all or nothing, as DeleteEvents above).
  absl::StatusOr<uint64_t> DeleteEvents(const std::string& agent_id,
                                        const std::vector<uint64_t>& event_ids);
  absl::StatusOr<std::vector<v1::AccessToken>> ListTokens();
  absl::Status RevokeToken(const std::string& token_id);
  absl::StatusOr<v1::CheckpointResponse> Checkpoint(const std::string& out_dir);

 private:
  /// The deadline, the token and, for a call about one agent, its routing header.
  void PrepareContext(grpc::ClientContext& context, std::string_view agent_id = {}) const;
  /// One unary call with this client's deadline, its status converted.
  template <typename Stub, typename Request, typename Response>
  absl::StatusOr<Response> Unary(Stub& stub,
                                 grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&,
                                                              Response*),
                                 const Request& request) const;

  ClientConfig config_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::AgentRegistry::Stub> agents_;
  std::unique_ptr<v1::EpisodicMemory::Stub> episodic_;
  std::unique_ptr<v1::Admin::Stub> admin_;
  std::unique_ptr<grpc::health::v1::Health::Stub> health_;
  std::unique_ptr<v1::SemanticMemory::Stub> semantic_;
  std::unique_ptr<v1::SpatialMemory::Stub> spatial_;
  absl::Status setup_;  ///< why the channel could not be made, if it could not
};

/// The one place where gRPC statuses become absl statuses on the client side.
absl::Status FromGrpcStatus(const grpc::Status& status);

}  // namespace ella::client
