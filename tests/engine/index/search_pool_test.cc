#include "index/search_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

namespace ella::engine {
namespace {

/// Runs one ParallelFor whose tasks count into a buffer that dies when the call returns, so a
/// helper running a task late (after the call) is a use-after-free under ASan and a wrong count
/// otherwise.
void ExpectEachTaskOnce(SearchPool& pool, size_t count) {
  auto runs = std::make_unique<std::atomic<int>[]>(count + 1);
  pool.ParallelFor(count, [&](size_t i) {
    ASSERT_LT(i, count);
    runs[i].fetch_add(1);
  });
  for (size_t i = 0; i < count; ++i)
    ASSERT_EQ(runs[i].load(), 1) << "task " << i << " of " << count;
}

TEST(SearchPoolTest, CountsTheCaller) {
  EXPECT_EQ(SearchPool(1).threads(), 1u);
  EXPECT_EQ(SearchPool(3).threads(), 3u);
}

TEST(SearchPoolTest, RunsEveryTaskExactlyOnce) {
  for (size_t threads : {1, 2, 4}) {
    SearchPool pool(threads);
    for (size_t count : {0, 1, 2, 3, 7, 64, 1000}) ExpectEachTaskOnce(pool, count);
  }
}

TEST(SearchPoolTest, ManyShortCallsNeverRunAStaleTask) {
  // Back-to-back calls with few tasks: helpers often wake after the caller has done them all
  // and must not claim a task of the next call under the old one's generation.
  SearchPool pool(4);
  for (int call = 0; call < 20000; ++call) ExpectEachTaskOnce(pool, 2 + call % 5);
}

TEST(SearchPoolTest, ConcurrentCallersEachRunTheirOwnTasks) {
  SearchPool pool(2);
  std::vector<std::thread> callers;
  std::atomic<int> failures{0};
  for (int t = 0; t < 3; ++t) {
    callers.emplace_back([&, t] {
      for (int call = 0; call < 500; ++call) {
        const size_t count = 2 + static_cast<size_t>((call + t) % 40);
        std::vector<int> owner(count, -1);
        std::atomic<int> ran{0};
        pool.ParallelFor(count, [&](size_t i) {
          owner[i] = t;
          ran.fetch_add(1);
        });
        if (ran.load() != static_cast<int>(count)) failures.fetch_add(1);
        for (int o : owner) failures += o != t;
      }
    });
  }
  for (std::thread& c : callers) c.join();
  EXPECT_EQ(failures.load(), 0);
}

TEST(SearchPoolTest, HelpersFinishTheirTasksBeforeTheCallReturns) {
  SearchPool pool(2);
  for (int call = 0; call < 200; ++call) {
    std::vector<uint64_t> sums(64, 0);
    pool.ParallelFor(sums.size(), [&](size_t i) {
      uint64_t s = 0;
      for (uint64_t k = 0; k < 20000; ++k) s += k ^ i;
      sums[i] = s;
    });
    for (size_t i = 0; i < sums.size(); ++i) {
      uint64_t expected = 0;
      for (uint64_t k = 0; k < 20000; ++k) expected += k ^ i;
      ASSERT_EQ(sums[i], expected) << "task " << i;
    }
  }
}

}  // namespace
}  // namespace ella::engine
