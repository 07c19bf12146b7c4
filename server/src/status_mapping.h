#pragma once

#include <grpcpp/support/status.h>

#include "absl/status/status.h"

namespace ella::server {

/// The one place where engine statuses become gRPC statuses (codes map one to one).
grpc::Status ToGrpcStatus(const absl::Status& status);

}  // namespace ella::server
