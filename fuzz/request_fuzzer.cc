// libFuzzer target: arbitrary bytes as each request message of the public API, through the
// real gRPC handlers (an in-process channel into a real server over RocksDB in a temp dir).
// The first byte picks the RPC; its top bit aims the call at the one existing agent, so the
// bytes reach validation and storage rather than stopping at NOT_FOUND.
#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "ella/memory/v1/admin.grpc.pb.h"
#include "ella/memory/v1/agent_registry.grpc.pb.h"
#include "ella/memory/v1/episodic_memory.grpc.pb.h"
#include "ella/memory/v1/semantic_memory.grpc.pb.h"
#include "ella/memory/v1/spatial_memory.grpc.pb.h"
#include "ella/server/memory_server.h"

namespace {

namespace v1 = ::ella::memory::v1;
constexpr char kAgent[] = "fuzz";

struct Target {
  std::string dir;
  std::unique_ptr<ella::server::MemoryServer> server;
  std::unique_ptr<v1::AgentRegistry::Stub> agents;
  std::unique_ptr<v1::EpisodicMemory::Stub> episodic;
  std::unique_ptr<v1::Admin::Stub> admin;
  std::unique_ptr<v1::SemanticMemory::Stub> semantic;
  std::unique_ptr<v1::SpatialMemory::Stub> spatial;
};

Target* target = nullptr;

void EnsureAgent() {
  grpc::ClientContext context;
  v1::CreateAgentRequest request;
  request.set_agent_id(kAgent);
  v1::Agent agent;
  (void)target->agents->CreateAgent(&context, request, &agent);  // ALREADY_EXISTS is fine
}

template <typename Request>
bool Parse(const std::string& bytes, Request& request, bool aim) {
  if (!request.ParseFromString(bytes)) return false;
  if (aim) request.set_agent_id(kAgent);
  return true;
}

/// One unary call on `stub` with the bytes as its request, after `bound` limits its work.
template <typename Stub, typename Request, typename Response, typename Bound>
void Call(Stub& stub, grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&, Response*),
          const std::string& bytes, bool aim, grpc::ClientContext& context, Bound bound) {
  Request r;
  Response out;
  if (!Parse(bytes, r, aim)) return;
  bound(r);
  (void)(stub.*method)(&context, r, &out);
}

template <typename Stub, typename Request, typename Response>
void Call(Stub& stub, grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&, Response*),
          const std::string& bytes, bool aim, grpc::ClientContext& context) {
  Call(stub, method, bytes, aim, context, [](Request&) {});
}

/// Coordinates within +-50 m: a search window of 1 M cells at most, so one input cannot take
/// minutes (the service's own limits allow 40 M-cell windows).
double Near(double v) { return std::isfinite(v) ? std::clamp(v, -50.0, 50.0) : v; }

void BoundPlan(v1::PlanPathRequest& r) {
  r.mutable_start()->set_x(Near(r.start().x()));
  r.mutable_start()->set_y(Near(r.start().y()));
  v1::Rect& g = *r.mutable_goal();
  g.set_min_x(Near(g.min_x())), g.set_min_y(Near(g.min_y()));
  g.set_max_x(Near(g.max_x())), g.set_max_y(Near(g.max_y()));
  for (v1::Vec3& p : *r.mutable_previous_path()) p.set_x(Near(p.x())), p.set_y(Near(p.y()));
}

void BoundMap(v1::GetOccupancyMapRequest& r) {
  if (r.max_side() == 0 || r.max_side() > 256) r.set_max_side(256);
}

void BoundRegions(v1::GetRegionsRequest& r) {
  while (r.buildings_size() > 16) r.mutable_buildings()->RemoveLast();
  for (v1::Building& b : *r.mutable_buildings()) {
    v1::Rect& f = *b.mutable_footprint();
    f.set_min_x(Near(f.min_x())), f.set_min_y(Near(f.min_y()));
    f.set_max_x(Near(f.max_x())), f.set_max_y(Near(f.max_y()));
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  spdlog::set_level(spdlog::level::off);
  target = new Target();
  std::string pattern = (std::filesystem::temp_directory_path() / "ella-fuzz-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) std::abort();
  target->dir = pattern;
  ella::server::ServerConfig config;
  config.listen = "127.0.0.1:0";
  config.engine.data_dir = target->dir + "/data";
  config.engine.search_threads = 1;
  absl::StatusOr<std::unique_ptr<ella::server::MemoryServer>> server =
      ella::server::MemoryServer::Start(config);
  if (!server.ok()) std::abort();
  target->server = *std::move(server);
  std::shared_ptr<grpc::Channel> channel = target->server->InProcessChannel();
  target->agents = v1::AgentRegistry::NewStub(channel);
  target->episodic = v1::EpisodicMemory::NewStub(channel);
  target->admin = v1::Admin::NewStub(channel);
  target->semantic = v1::SemanticMemory::NewStub(channel);
  target->spatial = v1::SpatialMemory::NewStub(channel);
  EnsureAgent();
  std::atexit([] { std::filesystem::remove_all(target->dir); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t selector = data[0];
  const bool aim = (selector & 0x80) != 0;
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  using S = v1::SemanticMemory::Stub;
  using P = v1::SpatialMemory::Stub;
  v1::SemanticMemory::Stub& semantic = *target->semantic;
  v1::SpatialMemory::Stub& spatial = *target->spatial;
  switch (selector % 31) {
    case 0: {
      v1::AddEventsRequest r;
      v1::AddEventsResponse out;
      if (Parse(bytes, r, aim)) (void)target->episodic->AddEvents(&context, r, &out);
      break;
    }
    case 1: {
      v1::GetEventRequest r;
      v1::Event out;
      if (Parse(bytes, r, aim)) (void)target->episodic->GetEvent(&context, r, &out);
      break;
    }
    case 2: {
      v1::ListEventsRequest r;
      if (!Parse(bytes, r, aim)) break;
      if (r.limit() == 0 || r.limit() > 64) r.set_limit(64);  // bounded work per input
      std::unique_ptr<grpc::ClientReader<v1::Event>> reader =
          target->episodic->ListEvents(&context, r);
      v1::Event event;
      while (reader->Read(&event)) {
      }
      (void)reader->Finish();
      break;
    }
    case 3: {
      v1::DeleteEventsRequest r;
      v1::DeleteEventsResponse out;
      if (Parse(bytes, r, aim)) (void)target->episodic->DeleteEvents(&context, r, &out);
      break;
    }
    case 4: {
      v1::RetrieveRequest r;
      v1::RetrieveResponse out;
      if (Parse(bytes, r, aim)) (void)target->episodic->Retrieve(&context, r, &out);
      break;
    }
    case 5: {
      v1::CreateAgentRequest r;
      v1::Agent out;
      if (r.ParseFromString(bytes)) (void)target->agents->CreateAgent(&context, r, &out);
      break;
    }
    case 6: {
      v1::GetAgentRequest r;
      v1::Agent out;
      if (Parse(bytes, r, aim)) (void)target->agents->GetAgent(&context, r, &out);
      break;
    }
    case 7: {
      v1::ListAgentsRequest r;
      v1::ListAgentsResponse out;
      if (r.ParseFromString(bytes)) (void)target->agents->ListAgents(&context, r, &out);
      break;
    }
    case 8: {
      v1::DeleteAgentRequest r;
      v1::DeleteAgentResponse out;
      if (Parse(bytes, r, aim)) (void)target->agents->DeleteAgent(&context, r, &out);
      EnsureAgent();
      break;
    }
    case 11:
      Call(semantic, &S::UpsertNodes, bytes, aim, context);
      break;
    case 12:
      Call(semantic, &S::GetNode, bytes, aim, context);
      break;
    case 13:
      Call(semantic, &S::ListNodes, bytes, aim, context);
      break;
    case 14:
      Call(semantic, &S::DeleteNode, bytes, aim, context);
      break;
    case 15:
      Call(semantic, &S::DeclarePredicates, bytes, aim, context);
      break;
    case 16:
      Call(semantic, &S::AddKnowledge, bytes, aim, context);
      break;
    case 17:
      Call(semantic, &S::QueryKnowledge, bytes, aim, context);
      break;
    case 18:
      Call(semantic, &S::Neighbors, bytes, aim, context);
      break;
    case 19:
      Call(semantic, &S::MultiHop, bytes, aim, context);
      break;
    case 20:
      Call(semantic, &S::History, bytes, aim, context);
      break;
    case 21:
      Call(semantic, &S::ImportSeedKnowledge, bytes, aim, context);
      break;
    case 22:
      Call(semantic, &S::Context, bytes, aim, context);
      break;
    case 23:
      Call(spatial, &P::IntegrateVoxels, bytes, aim, context);
      break;
    case 24:
      Call(spatial, &P::ObserveObjects, bytes, aim, context);
      break;
    case 25:
      Call(spatial, &P::ListPlaces, bytes, aim, context);
      break;
    case 26:
      Call(spatial, &P::GetOccupancyMap, bytes, aim, context, BoundMap);
      break;
    case 27:
      Call(spatial, &P::PlanPath, bytes, aim, context, BoundPlan);
      break;
    case 28:
      Call(spatial, &P::GetObject, bytes, aim, context);
      break;
    case 29:
      Call(spatial, &P::ListObjects, bytes, aim, context);
      break;
    case 30:
      Call(spatial, &P::GetRegions, bytes, aim, context, BoundRegions);
      break;
    case 9: {
      v1::CreateTokenRequest r;
      v1::CreateTokenResponse out;
      if (r.ParseFromString(bytes)) (void)target->admin->CreateToken(&context, r, &out);
      break;
    }
    default: {
      // Checkpoint is left out: its out_dir would let the fuzzer write anywhere on disk.
      v1::RevokeTokenRequest r;
      v1::RevokeTokenResponse out;
      if (r.ParseFromString(bytes)) (void)target->admin->RevokeToken(&context, r, &out);
      break;
    }
  }
  return 0;
}
