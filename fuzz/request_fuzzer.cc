// libFuzzer target: arbitrary bytes as each request message of the public API, through the
// real gRPC handlers (an in-process channel into a real server over RocksDB in a temp dir).
// The first byte picks the RPC; its top bit aims the call at the one existing agent, so the
// bytes reach validation and storage rather than stopping at NOT_FOUND.
#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "ella/memory/v1/admin.grpc.pb.h"
#include "ella/memory/v1/agent_registry.grpc.pb.h"
#include "ella/memory/v1/episodic_memory.grpc.pb.h"
#include "ella/memory/v1/semantic_memory.grpc.pb.h"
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

/// One unary SemanticMemory call with the bytes as its request.
template <typename Request, typename Response>
void CallSemantic(grpc::Status (v1::SemanticMemory::Stub::*method)(grpc::ClientContext*,
                                                                   const Request&, Response*),
                  const std::string& bytes, bool aim, grpc::ClientContext& context) {
  Request r;
  Response out;
  if (Parse(bytes, r, aim)) (void)(target->semantic.get()->*method)(&context, r, &out);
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
  switch (selector % 23) {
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
      CallSemantic(&S::UpsertNodes, bytes, aim, context);
      break;
    case 12:
      CallSemantic(&S::GetNode, bytes, aim, context);
      break;
    case 13:
      CallSemantic(&S::ListNodes, bytes, aim, context);
      break;
    case 14:
      CallSemantic(&S::DeleteNode, bytes, aim, context);
      break;
    case 15:
      CallSemantic(&S::DeclarePredicates, bytes, aim, context);
      break;
    case 16:
      CallSemantic(&S::AddKnowledge, bytes, aim, context);
      break;
    case 17:
      CallSemantic(&S::QueryKnowledge, bytes, aim, context);
      break;
    case 18:
      CallSemantic(&S::Neighbors, bytes, aim, context);
      break;
    case 19:
      CallSemantic(&S::MultiHop, bytes, aim, context);
      break;
    case 20:
      CallSemantic(&S::History, bytes, aim, context);
      break;
    case 21:
      CallSemantic(&S::ImportSeedKnowledge, bytes, aim, context);
      break;
    case 22:
      CallSemantic(&S::Context, bytes, aim, context);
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
