#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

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
  void RunTasks();

  std::vector<std::thread> helpers_;
  std::mutex busy_;  ///< held by the search that owns the helpers

  std::mutex mu_;
  std::condition_variable wake_, done_;
  const std::function<void(size_t)>* task_ = nullptr;  ///< guarded by mu_
  size_t count_ = 0;
  uint64_t generation_ = 0;  ///< guarded by mu_
  size_t running_ = 0;       ///< helpers still inside the current generation; guarded by mu_
  bool stop_ = false;        ///< guarded by mu_
  std::atomic<size_t> next_{0};
};

}  // namespace ella::engine
