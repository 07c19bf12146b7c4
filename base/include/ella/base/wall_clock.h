#pragma once

#include <chrono>
#include <cstdint>

namespace ella {

/// Microseconds since the Unix epoch by the wall clock: when the server stamps a record
/// (agents, tokens) or a query has no as-of time. Simulation times come from the caller.
inline int64_t WallClockMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace ella
