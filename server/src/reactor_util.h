#pragma once

#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <functional>

#include "absl/status/status.h"
#include "authorizer.h"
#include "ella/base/wall_clock.h"
#include "ella/engine/core/types.h"
#include "status_mapping.h"

namespace ella::server {

/// Wall-clock time for records the server stamps (agent and token creation).
inline engine::TimeMicros WallClockNow() { return ella::WallClockMicros(); }

/// Tells a long query to stop when the caller went away or its deadline passed.
inline std::function<absl::Status()> InterruptionOf(grpc::CallbackServerContext* context) {
  return [context] {
    if (context->IsCancelled()) return absl::CancelledError("the call was cancelled");
    if (std::chrono::system_clock::now() > context->deadline()) {
      return absl::DeadlineExceededError("the call's deadline passed during the retrieval");
    }
    return absl::OkStatus();
  };
}

/// Finishes a unary callback RPC with the engine's status. Failures the client did not cause
/// are logged: those are the ones an operator must see.
inline grpc::ServerUnaryReactor* FinishUnary(grpc::CallbackServerContext* context,
                                             const char* method, const absl::Status& status) {
  if (!status.ok()) {
    const auto code = status.code();
    const bool server_fault =
        code == absl::StatusCode::kInternal || code == absl::StatusCode::kDataLoss ||
        code == absl::StatusCode::kUnknown || code == absl::StatusCode::kUnavailable;
    if (server_fault) {
      spdlog::error("{} failed: {}", method, status.ToString());
    } else {
      spdlog::debug("{} rejected: {}", method, status.ToString());
    }
  }
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(ToGrpcStatus(status));
  return reactor;
}

/// Checks the caller may read (or, with `writes`, write) the agent, then finishes with what
/// `serve` returns.
template <typename Serve>
grpc::ServerUnaryReactor* HandleAgentCall(grpc::CallbackServerContext* context,
                                          const Authorizer* auth, const char* method,
                                          const std::string& agent_id, bool writes, Serve serve) {
  if (absl::Status s = auth->CheckAgent(*context, agent_id, writes); !s.ok()) {
    return FinishUnary(context, method, s);
  }
  return FinishUnary(context, method, serve());
}

}  // namespace ella::server
