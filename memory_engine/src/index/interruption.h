#pragma once

#include <atomic>
#include <functional>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"

namespace ella::engine {

/// A search's stop signal: RetrievalQuery::interrupted, asked from any worker thread between
/// units of work. The first non-OK answer sticks; later calls return at once.
class Interruption {
 public:
  explicit Interruption(const std::function<absl::Status()>& ask) : ask_(ask) {}

  /// Whether the search must stop (asks the query unless it already said so).
  bool Stop() {
    if (stopped_.load(std::memory_order_relaxed)) return true;
    if (!ask_) return false;
    absl::Status s = ask_();
    if (s.ok()) return false;
    absl::MutexLock lock(&mu_);
    if (!stopped_.load()) {
      status_ = std::move(s);
      stopped_.store(true);
    }
    return true;
  }
  /// OK, or why the search stopped.
  absl::Status status() {
    absl::MutexLock lock(&mu_);
    return status_;
  }

 private:
  const std::function<absl::Status()>& ask_;
  std::atomic<bool> stopped_{false};
  absl::Mutex mu_;
  absl::Status status_ ABSL_GUARDED_BY(mu_);
};

}  // namespace ella::engine
