#pragma once

#include <grpcpp/support/server_interceptor.h>

#include <chrono>
#include <cstdint>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"

namespace ella::server {

/// Counts the calls the server is running, through an interceptor that lives as long as each
/// call. Shutdown waits for this count instead of for the clients' idle connections to close,
/// which gRPC would otherwise wait for until the whole grace period has passed.
class CallsInFlight {
 public:
  /// An interceptor factory for ServerBuilder::experimental().SetInterceptorCreators; it must
  /// not outlive this object.
  std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> InterceptorFactory();

  /// Blocks until no call is running or `timeout` has passed; returns the calls still running.
  uint64_t WaitUntilIdle(std::chrono::milliseconds timeout);

  void Started();
  void Ended();

 private:
  absl::Mutex mu_;
  uint64_t running_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace ella::server
