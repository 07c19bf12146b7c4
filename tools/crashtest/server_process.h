#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace ella::tools::crashtest {

/// ella-memory-server as a child process on a free loopback port.
class ServerProcess {
 public:
  /// Starts the binary with `args` (plus --listen=127.0.0.1:0) and waits for its "listening on"
  /// line; UNAVAILABLE when it exits first.
  static absl::StatusOr<ServerProcess> Start(const std::string& binary,
                                             const std::vector<std::string>& args);
  ServerProcess(ServerProcess&& other) noexcept;
  ServerProcess& operator=(ServerProcess&& other) noexcept;
  ~ServerProcess();  ///< kills it if still running

  const std::string& address() const { return address_; }
  /// SIGKILL and reap: the crash.
  void Kill();

 private:
  ServerProcess() = default;
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  std::string address_;
};

}  // namespace ella::tools::crashtest
