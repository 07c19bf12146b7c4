#include "memory_port.h"

#include <spdlog/spdlog.h>

namespace ella::agent {

void LogRetry(const std::string& what, const absl::Status& status, int attempt,
              absl::Duration backoff) {
  spdlog::warn("{} unreachable ({}); attempt {} failed, retrying in {}", what, status.ToString(),
               attempt, absl::FormatDuration(backoff));
}

MemoryPort::MemoryPort(client::MemoryClient* client, const RetryPolicy& retry,
                       const std::atomic<bool>* stop)
    : client_(client), retry_(retry), stop_(stop), writer_([this] { SendWrites(); }) {}

MemoryPort::~MemoryPort() {
  {
    absl::MutexLock lock(&mu_);
    exit_ = true;
  }
  writer_.join();
}

void MemoryPort::Write(const char* name, std::function<absl::Status()> write) {
  ++calls_[name];
  absl::MutexLock lock(&mu_);
  const auto room = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return queue_.size() < kMaxQueuedWrites || !failure_.ok();  // while it fails, keep all
  };
  mu_.Await(absl::Condition(&room));
  queue_.push_back({name, std::move(write)});
}

absl::Status MemoryPort::Flush() {
  absl::MutexLock lock(&mu_);
  if (!failure_.ok()) return failure_;  // known to be away: no second wait for the same news
  const uint64_t failures = failures_;
  const auto done = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return queue_.empty() || failures_ != failures;
  };
  mu_.Await(absl::Condition(&done));
  return queue_.empty() ? absl::OkStatus() : failure_;
}

size_t MemoryPort::queued() const {
  absl::MutexLock lock(&mu_);
  return queue_.size();
}

void MemoryPort::SendWrites() {
  for (;;) {
    Pending* next = nullptr;
    {
      absl::MutexLock lock(&mu_);
      const auto ready = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
        return exit_ || !queue_.empty();
      };
      mu_.Await(absl::Condition(&ready));
      if (exit_) return;
      next = &queue_.front();  // stays queued (and counted) while it is sent
    }
    const absl::Status status =
        WithRetries(retry_, "memory server: " + next->name, stop_, [&] { return next->write(); });
    absl::MutexLock lock(&mu_);
    if (!status.ok() && Retryable(status)) {
      // Kept at the front and sent again; those waiting for it are told.
      spdlog::warn("memory server: {} writes queued until it answers ({})", queue_.size(),
                   status.ToString());
      ++failures_;
      failure_ = status;
      const auto exiting = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return exit_; };
      mu_.AwaitWithTimeout(absl::Condition(&exiting), retry_.initial_backoff);
      continue;
    }
    if (!status.ok()) {
      spdlog::error("memory server refused {}: {}; dropped", next->name, status.ToString());
    }
    failure_ = absl::OkStatus();
    queue_.pop_front();
  }
}

uint64_t MemoryPort::total_calls() const {
  uint64_t total = 0;
  for (const auto& [name, n] : calls_) total += n;
  return total;
}

}  // namespace ella::agent
