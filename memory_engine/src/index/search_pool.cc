#include "index/search_pool.h"

namespace ella::engine {
namespace {

constexpr uint64_t kIndexMask = 0xffffffffu;

/// The claim word's generation half: the low 32 bits of the generation (a helper would have to
/// sleep through 2^32 calls to mistake one for another).
uint64_t Tag(uint64_t generation) { return (generation & kIndexMask) << 32; }

}  // namespace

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

size_t SearchPool::RunTasks(uint64_t generation, size_t count,
                            const std::function<void(size_t)>* task) {
  const uint64_t tag = Tag(generation);
  size_t ran = 0;
  uint64_t claim = next_.load(std::memory_order_acquire);
  while ((claim & ~kIndexMask) == tag && (claim & kIndexMask) < count) {
    // Only a successful claim touches the task: the call it belongs to is then still waiting.
    if (!next_.compare_exchange_weak(claim, claim + 1, std::memory_order_acq_rel,
                                     std::memory_order_acquire)) {
      continue;
    }
    (*task)(static_cast<size_t>(claim & kIndexMask));
    ++ran;
    claim = next_.load(std::memory_order_acquire);
  }
  return ran;
}

void SearchPool::HelperLoop() {
  uint64_t seen = 0;
  absl::MutexLock lock(&mu_);
  while (true) {
    while (!stop_ && generation_ == seen) wake_.Wait(&mu_);
    if (stop_) return;
    seen = generation_;
    const std::function<void(size_t)>* task = task_;
    const size_t count = count_;
    if (task == nullptr) continue;  // that call has already returned
    mu_.Unlock();
    const size_t ran = RunTasks(seen, count, task);
    mu_.Lock();
    // A helper that claimed a task held its call open, so the generation is still `seen`.
    if (ran > 0) {
      finished_by_helpers_ += ran;
      done_.Signal();
    }
  }
}

void SearchPool::ParallelFor(size_t count, const std::function<void(size_t)>& task) {
  if (helpers_.empty() || count < 2 || count > kIndexMask || !busy_.TryLock()) {
    for (size_t i = 0; i < count; ++i) task(i);
    return;
  }
  uint64_t generation = 0;
  {
    absl::MutexLock lock(&mu_);
    generation = ++generation_;
    task_ = &task;
    count_ = count;
    finished_by_helpers_ = 0;
    next_.store(Tag(generation), std::memory_order_release);
  }
  wake_.SignalAll();
  const size_t mine = RunTasks(generation, count, &task);
  {
    absl::MutexLock lock(&mu_);
    while (mine + finished_by_helpers_ < count) done_.Wait(&mu_);
    task_ = nullptr;
  }
  busy_.Unlock();
}

}  // namespace ella::engine
