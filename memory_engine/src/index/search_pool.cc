#include "index/search_pool.h"

namespace ella::engine {

SearchPool::SearchPool(size_t threads) {
  for (size_t i = 1; i < threads; ++i) helpers_.emplace_back([this] { HelperLoop(); });
}

SearchPool::~SearchPool() {
  {
    absl::MutexLock lock(&mu_);
    stop_ = true;
  }
  wake_.SignalAll();
  for (std::thread& t : helpers_) t.join();
}

void SearchPool::RunTasks(const std::function<void(size_t)>& task) {
  for (size_t i = next_.fetch_add(1); i < count_; i = next_.fetch_add(1)) task(i);
}

void SearchPool::HelperLoop() {
  uint64_t seen = 0;
  absl::MutexLock lock(&mu_);
  while (true) {
    while (!stop_ && generation_ == seen) wake_.Wait(&mu_);
    if (stop_) return;
    seen = generation_;
    // Stays valid until every helper is done: the search waits for that before clearing it.
    const std::function<void(size_t)>* task = task_;
    mu_.Unlock();
    RunTasks(*task);
    mu_.Lock();
    if (--running_ == 0) done_.Signal();
  }
}

void SearchPool::ParallelFor(size_t count, const std::function<void(size_t)>& task) {
  if (helpers_.empty() || count < 2 || !busy_.TryLock()) {
    for (size_t i = 0; i < count; ++i) task(i);
    return;
  }
  {
    absl::MutexLock lock(&mu_);
    task_ = &task;
    count_ = count;
    next_.store(0);
    running_ = helpers_.size();
    ++generation_;
  }
  wake_.SignalAll();
  RunTasks(task);
  {
    absl::MutexLock lock(&mu_);
    while (running_ != 0) done_.Wait(&mu_);
    task_ = nullptr;
  }
  busy_.Unlock();
}

}  // namespace ella::engine
