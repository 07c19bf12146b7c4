#pragma once

#include <map>
#include <memory>
#include <set>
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

/// The server's bearer tokens. A plain secret is "ella_" + 32 random bytes (OpenSSL's CSPRNG),
/// shown once when created; RocksDB holds only its SHA-256, so a copy of the data directory
/// does not leak usable tokens. With a signing key (shared by every shard of a deployment), a
/// secret is instead the token's record signed with HMAC-SHA256 ("ellas_..."): any server with
/// the key accepts it, and revocations are kept as a list of token ids that the shard fan-out
/// copies to every shard. Thread-safe; authentication is a hash and a map lookup.
class AccessTokens {
 public:
  /// `signing_key` empty: plain tokens only. Otherwise at least kMinSigningKeyBytes
  /// (token_signing.h) bytes, checked by Engine::Open.
  AccessTokens(RocksStorage* storage, std::string signing_key);

  /// Reads every token and revocation; called once when the engine opens.
  absl::Status Load();

  /// Whether new tokens are signed (a signing key is set).
  bool signs() const { return !signing_key_.empty(); }

  /// A new token and its secret. INVALID_ARGUMENT: an agent token must name exactly one agent,
  /// an admin token none; names and agent ids are bounded (a signed token's record to 3 KiB).
  absl::StatusOr<std::pair<AccessToken, std::string>> Create(absl::string_view name, Role role,
                                                             std::vector<std::string> agent_ids,
                                                             TimeMicros now);
  /// The token a secret belongs to; UNAUTHENTICATED when none does, when it is revoked, or when
  /// a signed secret's signature does not match.
  absl::StatusOr<AccessToken> Authenticate(absl::string_view secret) const;
  /// The tokens issued here, ordered by token_id.
  std::vector<AccessToken> List() const;
  /// Ids of revoked signed tokens, sorted (empty without a signing key).
  std::vector<std::string> RevokedIds() const;
  /// Revokes a token: its record is deleted and, with a signing key, its id is recorded as
  /// revoked (in the same write). NOT_FOUND when no token here has the id, unless
  /// `even_if_unknown` and a signing key is set: then only the revocation is recorded, for a
  /// signed token issued by another shard (INVALID_ARGUMENT if the id is not "tok_" and 16 hex
  /// digits). Returns whether the token was issued here.
  absl::StatusOr<bool> Revoke(absl::string_view token_id, bool even_if_unknown, TimeMicros now);
  bool HasAdmin() const;

 private:
  RocksStorage* storage_;
  const std::string signing_key_;
  mutable absl::Mutex mu_;
  /// Hex SHA-256 of the secret -> token.
  std::map<std::string, AccessToken, std::less<>> by_hash_ ABSL_GUARDED_BY(mu_);
  /// Revoked signed tokens' ids.
  std::set<std::string, std::less<>> revoked_ ABSL_GUARDED_BY(mu_);
};

}  // namespace ella::engine
