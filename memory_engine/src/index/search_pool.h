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
/// concurrent queries never wait on each other here. Nor does a search wait for a helper that
/// has not started: it waits only for tasks a helper has claimed. (On a busy 2-vCPU host a
/// woken helper sometimes ran 10-40 ms late, after the caller had done every task itself.)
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
  /// Claims and runs the tasks of `generation` until none is left; returns how many it ran.
  size_t RunTasks(uint64_t generation, size_t count, const std::function<void(size_t)>* task);

  std::vector<std::thread> helpers_;
  absl::Mutex busy_;  ///< held by the search that owns the helpers

  absl::Mutex mu_ ABSL_ACQUIRED_AFTER(busy_);
  absl::CondVar wake_, done_;
  const std::function<void(size_t)>* task_ ABSL_GUARDED_BY(mu_) = nullptr;
  size_t count_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t generation_ ABSL_GUARDED_BY(mu_) = 0;
  /// Tasks of the current generation that helpers have finished.
  size_t finished_by_helpers_ ABSL_GUARDED_BY(mu_) = 0;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  /// The generation (high 32 bits) and its next unclaimed task (low 32 bits), in one word so
  /// that a helper waking late can never claim a task of a later call.
  std::atomic<uint64_t> next_{0};
};

}  // namespace ella::engine
