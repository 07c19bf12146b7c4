#include "calls_in_flight.h"

namespace ella::server {
namespace {

/// Created when a call arrives and destroyed when it is done: the call's lifetime.
class CountingInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit CountingInterceptor(CallsInFlight* calls) : calls_(calls) { calls_->Started(); }
  ~CountingInterceptor() override { calls_->Ended(); }
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    methods->Proceed();
  }

 private:
  CallsInFlight* calls_;
};

class CountingFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit CountingFactory(CallsInFlight* calls) : calls_(calls) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo*) override {
    return new CountingInterceptor(calls_);
  }

 private:
  CallsInFlight* calls_;
};

}  // namespace

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>
CallsInFlight::InterceptorFactory() {
  return std::make_unique<CountingFactory>(this);
}

void CallsInFlight::Started() {
  absl::MutexLock lock(&mu_);
  ++running_;
}

void CallsInFlight::Ended() {
  absl::MutexLock lock(&mu_);
  --running_;
}

uint64_t CallsInFlight::WaitUntilIdle(std::chrono::milliseconds timeout) {
  absl::MutexLock lock(&mu_);
  const auto idle = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return running_ == 0; };
  mu_.AwaitWithTimeout(absl::Condition(&idle), absl::FromChrono(timeout));
  return running_;
}

}  // namespace ella::server
