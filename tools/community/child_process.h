#pragma once

// The processes ella-community starts: one memory server, one simulator, one agent per
// character. Each child's stdout and stderr go to its own log file.
#include <sys/types.h>

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace ella::community {

class ChildProcess {
 public:
  /// Starts argv[0] (a path) with its output appended to `log_path`.
  static absl::StatusOr<ChildProcess> Spawn(const std::vector<std::string>& argv,
                                            const std::string& log_path);
  ChildProcess() = default;

  pid_t pid() const { return pid_; }
  const std::string& name() const { return name_; }
  /// Whether it has exited (reaps it); its exit code in `*code` (128 + signal when killed).
  bool Exited(int* code = nullptr);
  /// SIGTERM, then SIGKILL if it has not exited within `grace`; its exit code.
  int Stop(absl::Duration grace);

 private:
  pid_t pid_ = -1;
  std::string name_;
  bool exited_ = false;
  int code_ = 0;
};

/// CPU seconds (user and system) of the children reaped so far.
double ChildrenCpuSeconds();

/// A loopback TCP port free right now (the kernel's pick for port 0).
absl::StatusOr<int> FreeLoopbackPort();

}  // namespace ella::community
