#pragma once

// The agent's side of the memory server: every call with retries while the server is
// unreachable or restarting, a count per RPC (the benchmark's "memory calls per simulated
// hour"), and writes sent in order by a thread of their own, kept and sent again while the
// server is away, so nothing the agent produced is dropped and the agent need not wait for
// answers it does not use.
#include <atomic>
#include <deque>
#include <functional>
#include <map>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "ella/client/memory_client.h"
#include "retry.h"

namespace ella::agent {

namespace v1 = ::ella::memory::v1;

class MemoryPort {
 public:
  /// Starts the writer thread.
  MemoryPort(client::MemoryClient* client, const RetryPolicy& retry, const std::atomic<bool>* stop);
  /// Ends the writer thread after the write it is sending; call Flush first to send the rest.
  ~MemoryPort();
  MemoryPort(const MemoryPort&) = delete;
  MemoryPort& operator=(const MemoryPort&) = delete;

  /// One call, retried while the server is down. `name` is the RPC, for counts and logs. The
  /// writes queued before it are sent first (or have failed for now), so it sees them.
  template <typename Request, typename Response>
  absl::StatusOr<Response> Call(
      const char* name, absl::StatusOr<Response> (client::MemoryClient::*method)(const Request&),
      const Request& request) {
    ++calls_[name];
    (void)Flush();
    return WithRetries(retry_, std::string("memory server: ") + name, stop_,
                       [&] { return (client_->*method)(request); });
  }

  /// A write whose answer the agent does not need: queued for the writer thread, which sends
  /// the writes in order while the agent steps on (its server work overlaps the simulator's
  /// step), retrying while the server is away. `write` returns its status; a status that is not
  /// Retryable is the write's own fault and is logged and dropped. Waits while
  /// `kMaxQueuedWrites` are queued and the server answers, so a slow server slows the agent
  /// instead of growing the queue.
  void Write(const char* name, std::function<absl::Status()> write);
  /// Waits until the queued writes are sent; the status of the first that still fails once its
  /// retries gave up (it stays queued and is sent again).
  absl::Status Flush();
  /// Writes queued or being sent.
  size_t queued() const;

  const std::map<std::string, uint64_t>& calls() const { return calls_; }
  uint64_t total_calls() const;

  static constexpr size_t kMaxQueuedWrites = 32;

 private:
  struct Pending {
    std::string name;
    std::function<absl::Status()> write;
  };
  void SendWrites();

  client::MemoryClient* client_;
  RetryPolicy retry_;
  const std::atomic<bool>* stop_;
  std::map<std::string, uint64_t> calls_;  ///< the agent's thread only

  mutable absl::Mutex mu_;
  std::deque<Pending> queue_ ABSL_GUARDED_BY(mu_);  ///< the front is the one being sent
  /// Bumped each time the front write's retries give up; `failure_` is that status.
  uint64_t failures_ ABSL_GUARDED_BY(mu_) = 0;
  absl::Status failure_ ABSL_GUARDED_BY(mu_);
  bool exit_ ABSL_GUARDED_BY(mu_) = false;
  std::thread writer_;
};

}  // namespace ella::agent
