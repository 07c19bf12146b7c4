#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "ella/engine/core/types.h"

namespace ella::engine {

class RocksStorage;

/// What a token may do (the server enforces it; DESIGN section 7).
enum class Role {
  kAgent = 1,     ///< read and write the memory of its one agent
  kObserver = 2,  ///< read only: the listed agents, or every agent when none is listed
  kAdmin = 3,     ///< everything: the agent registry, tokens, backups
};

/// Parses "agent", "observer" or "admin"; INVALID_ARGUMENT otherwise.
absl::StatusOr<Role> ParseRole(absl::string_view name);
const char* RoleName(Role role);

/// A token as it is listed: never the secret.
struct AccessToken {
  std::string token_id;  ///< public handle: "tok_" + 16 hex digits
  std::string name;      ///< who it is for, free text
  Role role = Role::kAgent;
  std::vector<std::string> agent_ids;  ///< agent: exactly one; observer: empty means all
  TimeMicros created_at = 0;
};

/// Whether the token may read (write = false) or write an agent's memory: OK or
/// PERMISSION_DENIED naming what is missing. The agent's existence plays no part, so a denied
/// caller learns nothing about other agents.
absl::Status CheckAgentAccess(const AccessToken& token, absl::string_view agent_id, bool write);
/// Whether ListAgents shows the agent to the token.
bool CanSeeAgent(const AccessToken& token, absl::string_view agent_id);
/// OK for admin tokens, PERMISSION_DENIED otherwise.
absl::Status CheckAdmin(const AccessToken& token);

/// The server's bearer tokens. A secret is 32 random bytes (OpenSSL's CSPRNG), shown once when
/// created; RocksDB holds only its SHA-256, so a copy of the data directory does not leak
/// usable tokens. Thread-safe; authentication is a hash and a map lookup.
class AccessTokens {
 public:
  explicit AccessTokens(RocksStorage* storage);

  /// Reads every token; called once when the engine opens.
  absl::Status Load();

  /// A new token and its secret. INVALID_ARGUMENT: an agent token must name exactly one agent,
  /// an admin token none; names and agent ids are bounded.
  absl::StatusOr<std::pair<AccessToken, std::string>> Create(absl::string_view name, Role role,
                                                             std::vector<std::string> agent_ids,
                                                             TimeMicros now);
  /// The token a secret belongs to; UNAUTHENTICATED when none does.
  absl::StatusOr<AccessToken> Authenticate(absl::string_view secret) const;
  /// All tokens, ordered by token_id.
  std::vector<AccessToken> List() const;
  /// NOT_FOUND when no token has the id.
  absl::Status Revoke(absl::string_view token_id);
  bool HasAdmin() const;

 private:
  RocksStorage* storage_;
  mutable absl::Mutex mu_;
  /// Hex SHA-256 -> token.
  std::map<std::string, AccessToken, std::less<>> by_hash_ ABSL_GUARDED_BY(mu_);
};

}  // namespace ella::engine
