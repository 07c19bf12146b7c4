#include "bandwidth.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <random>
#include <thread>
#include <vector>

namespace ella::tools::bench {
namespace {

/// Four independent sums: enough loads in flight that the memory, not the adds, sets the pace.
uint64_t Sum(const uint64_t* v, size_t n) {
  uint64_t a = 0, b = 0, c = 0, d = 0;
  size_t i = 0;
  for (; i + 4 <= n; i += 4) a += v[i], b += v[i + 1], c += v[i + 2], d += v[i + 3];
  for (; i < n; ++i) a += v[i];
  return a + b + c + d;
}

}  // namespace

double MeasureReadBandwidth(size_t threads, size_t bytes, int passes) {
  threads = std::max<size_t>(1, threads);
  const size_t n = bytes / sizeof(uint64_t);
  std::vector<uint64_t> buffer(n);
  for (size_t i = 0; i < n; ++i) buffer[i] = i;
  std::vector<uint64_t> sums(threads);
  double best = 0;
  for (int pass = 0; pass <= passes; ++pass) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::thread> workers;
    const size_t per = (n + threads - 1) / threads;
    for (size_t t = 0; t < threads; ++t) {
      workers.emplace_back([&, t] {
        const size_t begin = std::min(n, t * per), end = std::min(n, begin + per);
        sums[t] = Sum(buffer.data() + begin, end - begin);
      });
    }
    for (std::thread& w : workers) w.join();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (pass > 0) best = std::max(best, static_cast<double>(n * sizeof(uint64_t)) / seconds / 1e9);
  }
  // The sums are used, so no pass can be optimised away.
  volatile uint64_t sink = 0;
  for (uint64_t s : sums) sink = sink + s;
  return best;
}

Stalls MeasureStalls(size_t threads, size_t bytes, double seconds) {
  using Clock = std::chrono::steady_clock;
  constexpr double kStallMs = 5.0;
  threads = std::max<size_t>(1, threads);
  const size_t n = std::max<size_t>(1, bytes / sizeof(uint64_t));
  std::vector<uint64_t> buffer(n);
  for (size_t i = 0; i < n; ++i) buffer[i] = i;
  std::vector<size_t> stalls(threads, 0);
  std::vector<double> longest(threads, 0);
  std::vector<uint64_t> sums(threads, 0);
  std::vector<std::thread> workers;
  for (size_t t = 0; t < threads; ++t) {
    workers.emplace_back([&, t] {
      std::mt19937_64 rng(t + 1);
      const Clock::time_point start = Clock::now();
      Clock::time_point last = start;
      uint64_t sum = 0;
      while (std::chrono::duration<double>(last - start).count() < seconds) {
        for (int k = 0; k < 64; ++k) sum += buffer[rng() % n];
        const Clock::time_point now = Clock::now();
        const double gap_ms = std::chrono::duration<double, std::milli>(now - last).count();
        stalls[t] += gap_ms > kStallMs;
        longest[t] = std::max(longest[t], gap_ms);
        last = now;
      }
      sums[t] = sum;
    });
  }
  for (std::thread& w : workers) w.join();
  volatile uint64_t sink = 0;
  for (uint64_t s : sums) sink = sink + s;
  Stalls result;
  for (size_t t = 0; t < threads; ++t) {
    result.per_second += static_cast<double>(stalls[t]) / seconds;
    result.max_ms = std::max(result.max_ms, longest[t]);
  }
  return result;
}

}  // namespace ella::tools::bench
