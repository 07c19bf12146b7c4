#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"

namespace ella::engine {

/// Below this many index chunks (about 30k events) a search stays on the calling thread: waking
/// a helper costs more than it saves.
inline constexpr size_t kMinChunksForHelpers = 8;

/// Helper threads that let one large search use every core. The calling thread always works
/// too; when another search holds the helpers, the caller simply runs all its tasks itself, so
/// concurrent queries never wait on each other here.
class SearchPool {
 public:
  /// `threads` counts the caller: 1 means no helpers.
  explicit SearchPool(size_t threads);
  ~SearchPool();
  SearchPool(const SearchPool&) = delete;
  SearchPool& operator=(const SearchPool&) = delete;

  size_t threads() const { return helpers_.size() + 1; }

  /// Runs task(0) .. task(count - 1), each exactly once, and returns when all have finished.
  void ParallelFor(size_t count, const std::function<void(size_t)>& task);

 private:
  void HelperLoop();
  void RunTasks(const std::function<void(size_t)>& task);

  std::vector<std::thread> helpers_;
  absl::Mutex busy_;  ///< held by the search that owns the helpers

  absl::Mutex mu_ ABSL_ACQUIRED_AFTER(busy_);
  absl::CondVar wake_, done_;
  const std::function<void(size_t)>* task_ ABSL_GUARDED_BY(mu_) = nullptr;
  /// Tasks of the current generation; written under mu_ before the helpers wake, read by them
  /// after (the wake-up orders it).
  size_t count_ = 0;
  uint64_t generation_ ABSL_GUARDED_BY(mu_) = 0;
  /// Helpers still inside the current generation.
  size_t running_ ABSL_GUARDED_BY(mu_) = 0;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  std::atomic<size_t> next_{0};
};

}  // namespace ella::engine
