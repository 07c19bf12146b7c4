#pragma once

// Retries with backoff for the agent's two servers: a simulator or memory server that is
// unreachable or restarting is waited for with a log line per attempt, never a crash or a
// silent idle.
#include <atomic>
#include <string>
#include <type_traits>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace ella::agent {

struct RetryPolicy {
  absl::Duration initial_backoff = absl::Milliseconds(200);  ///< after the first failure
  absl::Duration max_backoff = absl::Seconds(5);             ///< doubling stops here
  absl::Duration give_up_after = absl::Minutes(2);           ///< then the last error is returned
};

/// What a server answers while it is down or restarting; anything else is the caller's. A call
/// that ran out of time (DEADLINE_EXCEEDED) is not asked again: a slow query would only be slow
/// again, and the agent decides without its answer.
inline bool Retryable(const absl::Status& status) { return absl::IsUnavailable(status); }

/// Logs one failed attempt (spdlog, warning level).
void LogRetry(const std::string& what, const absl::Status& status, int attempt,
              absl::Duration backoff);

/// Runs `call` until it succeeds, fails with a status that is not Retryable, `give_up_after`
/// has passed, or `*stop` is set; waits with doubling backoff between attempts.
template <typename Call>
auto WithRetries(const RetryPolicy& policy, const std::string& what, const std::atomic<bool>* stop,
                 Call call) -> decltype(call()) {
  const absl::Time give_up = absl::Now() + policy.give_up_after;
  absl::Duration backoff = policy.initial_backoff;
  for (int attempt = 1;; ++attempt) {
    auto result = call();
    absl::Status status;
    if constexpr (std::is_same_v<decltype(result), absl::Status>) {
      status = result;
    } else {
      status = result.status();
    }
    if (status.ok() || !Retryable(status) || absl::Now() + backoff > give_up ||
        (stop != nullptr && stop->load())) {
      return result;
    }
    LogRetry(what, status, attempt, backoff);
    absl::SleepFor(backoff);
    backoff = std::min(backoff * 2, policy.max_backoff);
  }
}

}  // namespace ella::agent
