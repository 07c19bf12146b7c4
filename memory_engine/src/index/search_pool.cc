#include "index/search_pool.h"

namespace ella::engine {

SearchPool::SearchPool(size_t threads) {
  for (size_t i = 1; i < threads; ++i) helpers_.emplace_back([this] { HelperLoop(); });
}

SearchPool::~SearchPool() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

void SearchPool::RunTasks() {
  for (size_t i = next_.fetch_add(1); i < count_; i = next_.fetch_add(1)) (*task_)(i);
}

void SearchPool::HelperLoop() {
  uint64_t seen = 0;
  std::unique_lock lock(mu_);
  while (true) {
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    lock.unlock();
    RunTasks();
    lock.lock();
    if (--running_ == 0) done_.notify_one();
  }
}

void SearchPool::ParallelFor(size_t count, const std::function<void(size_t)>& task) {
  std::unique_lock busy(busy_, std::try_to_lock);
  if (helpers_.empty() || count < 2 || !busy.owns_lock()) {
    for (size_t i = 0; i < count; ++i) task(i);
    return;
  }
  {
    std::lock_guard lock(mu_);
    task_ = &task;
    count_ = count;
    next_.store(0);
    running_ = helpers_.size();
    ++generation_;
  }
  wake_.notify_all();
  RunTasks();
  std::unique_lock lock(mu_);
  done_.wait(lock, [&] { return running_ == 0; });
  task_ = nullptr;
}

}  // namespace ella::engine
