#pragma once

#include "absl/synchronization/mutex.h"

namespace ella {

/// Turns off absl::Mutex's lock-order graph for this process. An Abseil built without NDEBUG
/// (Debian's is) records the order of every pair of locks it sees and aborts on a cycle: a
/// useful check that the tests keep, but it takes a process-wide lock on every acquisition and
/// makes each one about four times as costly. Servers, benchmarks and tools call this first
/// thing in main().
inline void DisableLockOrderChecks() {
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
}

}  // namespace ella
