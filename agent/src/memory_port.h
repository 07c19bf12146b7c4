#pragma once

// The agent's side of the memory server: every call with retries while the server is
// unreachable or restarting, a count per RPC (the benchmark's "memory calls per simulated
// hour"), and writes that still fail kept in order and sent again before the next ones, so
// nothing the agent produced is dropped while the server is away.
#include <atomic>
#include <deque>
#include <functional>
#include <map>
#include <string>

#include "absl/status/statusor.h"
#include "ella/client/memory_client.h"
#include "retry.h"

namespace ella::agent {

namespace v1 = ::ella::memory::v1;

class MemoryPort {
 public:
  MemoryPort(client::MemoryClient* client, const RetryPolicy& retry, const std::atomic<bool>* stop)
      : client_(client), retry_(retry), stop_(stop) {}

  /// One call, retried while the server is down. `name` is the RPC, for counts and logs.
  template <typename Request, typename Response>
  absl::StatusOr<Response> Call(
      const char* name, absl::StatusOr<Response> (client::MemoryClient::*method)(const Request&),
      const Request& request) {
    ++calls_[name];
    return WithRetries(retry_, std::string("memory server: ") + name, stop_,
                       [&] { return (client_->*method)(request); });
  }

  /// A write whose answer the agent does not need: sent now, or, while earlier writes wait for
  /// the server, queued behind them (Flush sends them in order). `write` returns its
  /// status; a status that is not Retryable is the write's own fault and is logged and dropped.
  void Write(const char* name, std::function<absl::Status()> write);
  /// Sends the queued writes in order; stops at the first that still fails.
  absl::Status Flush();
  size_t queued() const { return queue_.size(); }

  const std::map<std::string, uint64_t>& calls() const { return calls_; }
  uint64_t total_calls() const;

 private:
  struct Pending {
    std::string name;
    std::function<absl::Status()> write;
  };

  client::MemoryClient* client_;
  RetryPolicy retry_;
  const std::atomic<bool>* stop_;
  std::map<std::string, uint64_t> calls_;
  std::deque<Pending> queue_;
};

}  // namespace ella::agent
