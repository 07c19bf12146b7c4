#include "authorizer.h"

#include "absl/strings/match.h"
#include "absl/strings/string_view.h"
#include "ella/base/status_macros.h"

namespace ella::server {
namespace {

constexpr absl::string_view kBearer = "Bearer ";

}  // namespace

absl::StatusOr<std::optional<engine::AccessToken>> Authorizer::Caller(
    const grpc::ServerContextBase& context) const {
  if (!enabled_) return std::nullopt;
  const auto& metadata = context.client_metadata();
  const auto range = metadata.equal_range("authorization");
  if (range.first == range.second) {
    return absl::UnauthenticatedError(
        "this server requires a bearer token: send \"authorization: Bearer <secret>\" metadata "
        "(ellactl --token, ClientConfig::token)");
  }
  if (std::next(range.first) != range.second) {
    return absl::UnauthenticatedError("more than one authorization header");
  }
  const absl::string_view value(range.first->second.data(), range.first->second.size());
  if (!absl::StartsWith(value, kBearer)) {
    return absl::UnauthenticatedError("the authorization header is not \"Bearer <secret>\"");
  }
  ASSIGN_OR_RETURN(engine::AccessToken token, tokens_->Authenticate(value.substr(kBearer.size())));
  return std::optional<engine::AccessToken>(std::move(token));
}

absl::Status Authorizer::CheckAgent(const grpc::ServerContextBase& context,
                                    absl::string_view agent_id, bool write) const {
  ASSIGN_OR_RETURN(std::optional<engine::AccessToken> caller, Caller(context));
  if (!caller.has_value()) return absl::OkStatus();
  return engine::CheckAgentAccess(*caller, agent_id, write);
}

absl::Status Authorizer::CheckAdmin(const grpc::ServerContextBase& context) const {
  ASSIGN_OR_RETURN(std::optional<engine::AccessToken> caller, Caller(context));
  if (!caller.has_value()) return absl::OkStatus();
  return engine::CheckAdmin(*caller);
}

}  // namespace ella::server
