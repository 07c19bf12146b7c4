#include "memory_port.h"

#include <spdlog/spdlog.h>

namespace ella::agent {

void LogRetry(const std::string& what, const absl::Status& status, int attempt,
              absl::Duration backoff) {
  spdlog::warn("{} unreachable ({}); attempt {} failed, retrying in {}", what, status.ToString(),
               attempt, absl::FormatDuration(backoff));
}

void MemoryPort::Write(const char* name, std::function<absl::Status()> write) {
  ++calls_[name];
  const bool waiting = !queue_.empty();
  queue_.push_back({name, std::move(write)});
  if (waiting) return;  // the server is away: the next Flush (one per step) sends them in order
  if (absl::Status flushed = Flush(); !flushed.ok()) {
    spdlog::warn("memory server: {} writes queued until it answers ({})", queue_.size(),
                 flushed.ToString());
  }
}

absl::Status MemoryPort::Flush() {
  while (!queue_.empty()) {
    Pending& next = queue_.front();
    const absl::Status status =
        WithRetries(retry_, "memory server: " + next.name, stop_, [&] { return next.write(); });
    if (!status.ok() && Retryable(status)) return status;
    if (!status.ok()) {
      spdlog::error("memory server refused {}: {}; dropped", next.name, status.ToString());
    }
    queue_.pop_front();
  }
  return absl::OkStatus();
}

uint64_t MemoryPort::total_calls() const {
  uint64_t total = 0;
  for (const auto& [name, n] : calls_) total += n;
  return total;
}

}  // namespace ella::agent
