#pragma once

#include <grpcpp/grpcpp.h>

#include <optional>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ella/engine/core/access_tokens.h"

namespace ella::server {

/// Checks every call's bearer token ("authorization: Bearer <secret>") against the engine's
/// access tokens. Disabled (the loopback default), every call is allowed.
class Authorizer {
 public:
  Authorizer(engine::AccessTokens* tokens, bool enabled) : tokens_(tokens), enabled_(enabled) {}

  bool enabled() const { return enabled_; }

  /// The caller's token: nullopt when authentication is off; UNAUTHENTICATED without a valid
  /// one.
  absl::StatusOr<std::optional<engine::AccessToken>> Caller(
      const grpc::ServerContextBase& context) const;

  /// OK when the caller may read (write = false) or write the agent's memory.
  absl::Status CheckAgent(const grpc::ServerContextBase& context, absl::string_view agent_id,
                          bool write) const;
  /// OK for admin callers.
  absl::Status CheckAdmin(const grpc::ServerContextBase& context) const;

 private:
  engine::AccessTokens* tokens_;
  bool enabled_;
};

}  // namespace ella::server
