#include "ella/engine/core/access_tokens.h"

#include <openssl/evp.h>
#include <openssl/rand.h>

#include <mutex>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/rocks_storage.h"
#include "core/token_signing.h"
#include "ella/base/status_macros.h"
#include "ella/memory/storage/records.pb.h"

namespace ella::engine {
namespace {

constexpr char kTokenKeyPrefix[] = "token/";
constexpr char kRevokedKeyPrefix[] = "revoked_token/";
constexpr char kSecretPrefix[] = "ella_";
constexpr size_t kSecretBytes = 32;
constexpr size_t kMaxNameBytes = 256;
constexpr size_t kMaxAgentIds = 1024;
constexpr size_t kMaxAgentIdBytes = 1024;

std::string Sha256Hex(absl::string_view data) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_Digest(data.data(), data.size(), digest, &length, EVP_sha256(), nullptr);
  return absl::BytesToHexString(absl::string_view(reinterpret_cast<const char*>(digest), length));
}

absl::StatusOr<std::string> RandomHex(size_t bytes) {
  std::string buffer(bytes, '\0');
  if (RAND_bytes(reinterpret_cast<unsigned char*>(buffer.data()), static_cast<int>(bytes)) != 1) {
    return absl::InternalError("the system random generator failed");
  }
  return absl::BytesToHexString(buffer);
}

/// "tok_" and 16 lowercase hex digits, as Create makes them.
bool IsTokenId(absl::string_view id) {
  if (id.size() != 20 || !absl::StartsWith(id, "tok_")) return false;
  for (char c : id.substr(4)) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

AccessToken FromRecord(const ella::memory::storage::AccessTokenRecord& r) {
  return AccessToken{r.token_id(),
                     r.name(),
                     static_cast<Role>(r.role()),
                     {r.agent_ids().begin(), r.agent_ids().end()},
                     r.created_at_us()};
}

}  // namespace

absl::StatusOr<Role> ParseRole(absl::string_view name) {
  if (name == "agent") return Role::kAgent;
  if (name == "observer") return Role::kObserver;
  if (name == "admin") return Role::kAdmin;
  return absl::InvalidArgumentError(
      absl::StrCat("role: \"", name, "\" is not one of agent, observer, admin"));
}

const char* RoleName(Role role) {
  switch (role) {
    case Role::kAgent:
      return "agent";
    case Role::kObserver:
      return "observer";
    case Role::kAdmin:
      return "admin";
  }
  return "unknown";
}

bool CanSeeAgent(const AccessToken& token, absl::string_view agent_id) {
  if (token.role == Role::kAdmin) return true;
  if (token.role == Role::kObserver && token.agent_ids.empty()) return true;
  for (const std::string& a : token.agent_ids) {
    if (a == agent_id) return true;
  }
  return false;
}

absl::Status CheckAgentAccess(const AccessToken& token, absl::string_view agent_id, bool write) {
  if (!CanSeeAgent(token, agent_id)) {
    return absl::PermissionDeniedError(absl::StrCat(RoleName(token.role), " token ", token.token_id,
                                                    " has no access to agent \"", agent_id, "\""));
  }
  if (write && token.role == Role::kObserver) {
    return absl::PermissionDeniedError(absl::StrCat(
        "observer token ", token.token_id,
        " is read-only (retrievals must set read_only, which leaves last-access times alone)"));
  }
  return absl::OkStatus();
}

absl::Status CheckAdmin(const AccessToken& token) {
  if (token.role == Role::kAdmin) return absl::OkStatus();
  return absl::PermissionDeniedError(
      absl::StrCat(RoleName(token.role), " token ", token.token_id, " is not an admin token"));
}

AccessTokens::AccessTokens(RocksStorage* storage, std::string signing_key)
    : storage_(storage), signing_key_(std::move(signing_key)) {}

absl::Status AccessTokens::Load() {
  absl::MutexLock lock(&mu_);
  by_hash_.clear();
  revoked_.clear();
  std::unique_ptr<rocksdb::Iterator> it =
      storage_->NewIterator(Family::kMeta, rocksdb::ReadOptions());
  for (it->Seek(kTokenKeyPrefix); it->Valid() && it->key().starts_with(kTokenKeyPrefix);
       it->Next()) {
    ella::memory::storage::AccessTokenRecord record;
    if (!record.ParseFromArray(it->value().data(), static_cast<int>(it->value().size())) ||
        record.role() < 1 || record.role() > 3) {
      return absl::DataLossError(absl::StrCat("malformed access token ", it->key().ToString()));
    }
    const std::string key = it->key().ToString();
    by_hash_.emplace(key.substr(sizeof(kTokenKeyPrefix) - 1), FromRecord(record));
  }
  RETURN_IF_ERROR(FromRocks(it->status(), "reading access tokens"));
  for (it->Seek(kRevokedKeyPrefix); it->Valid() && it->key().starts_with(kRevokedKeyPrefix);
       it->Next()) {
    ella::memory::storage::RevokedTokenRecord record;
    if (!record.ParseFromArray(it->value().data(), static_cast<int>(it->value().size()))) {
      return absl::DataLossError(absl::StrCat("malformed revocation ", it->key().ToString()));
    }
    revoked_.insert(record.token_id());
  }
  return FromRocks(it->status(), "reading token revocations");
}

absl::StatusOr<std::pair<AccessToken, std::string>> AccessTokens::Create(
    absl::string_view name, Role role, std::vector<std::string> agent_ids, TimeMicros now) {
  if (name.size() > kMaxNameBytes) {
    return absl::InvalidArgumentError(absl::StrCat("name: longer than ", kMaxNameBytes, " bytes"));
  }
  if (role != Role::kAgent && role != Role::kObserver && role != Role::kAdmin) {
    return absl::InvalidArgumentError("role: must be agent, observer or admin");
  }
  if (role == Role::kAgent && agent_ids.size() != 1) {
    return absl::InvalidArgumentError("agent_ids: an agent token names exactly one agent");
  }
  if (role == Role::kAdmin && !agent_ids.empty()) {
    return absl::InvalidArgumentError("agent_ids: an admin token reaches every agent; list none");
  }
  if (agent_ids.size() > kMaxAgentIds) {
    return absl::InvalidArgumentError(absl::StrCat("agent_ids: more than ", kMaxAgentIds));
  }
  for (size_t i = 0; i < agent_ids.size(); ++i) {
    if (agent_ids[i].empty() || agent_ids[i].size() > kMaxAgentIdBytes) {
      return absl::InvalidArgumentError(
          absl::StrCat("agent_ids[", i, "]: must be 1 to ", kMaxAgentIdBytes, " bytes"));
    }
  }
  ASSIGN_OR_RETURN(const std::string id, RandomHex(8));
  AccessToken token{absl::StrCat("tok_", id), std::string(name), role, std::move(agent_ids), now};
  ella::memory::storage::AccessTokenRecord record;
  record.set_token_id(token.token_id);
  record.set_name(token.name);
  record.set_role(static_cast<int>(role));
  for (const std::string& a : token.agent_ids) record.add_agent_ids(a);
  record.set_created_at_us(now);
  std::string secret;
  if (signs()) {
    ASSIGN_OR_RETURN(secret, SignToken(record, signing_key_));
  } else {
    ASSIGN_OR_RETURN(const std::string secret_hex, RandomHex(kSecretBytes));
    secret = absl::StrCat(kSecretPrefix, secret_hex);
  }
  // A signed token is kept here too, so this shard lists it and can revoke it by id.
  const std::string hash = Sha256Hex(secret);
  absl::MutexLock lock(&mu_);
  rocksdb::WriteBatch batch;
  batch.Put(storage_->handle(Family::kMeta), absl::StrCat(kTokenKeyPrefix, hash),
            record.SerializeAsString());
  RETURN_IF_ERROR(storage_->Write(batch));
  by_hash_.emplace(hash, token);
  return std::pair{std::move(token), secret};
}

absl::StatusOr<AccessToken> AccessTokens::Authenticate(absl::string_view secret) const {
  if (absl::StartsWith(secret, kSignedSecretPrefix)) {
    if (!signs()) {
      return absl::UnauthenticatedError(
          "the bearer token is signed, but this server has no token signing key "
          "(ella-memory-server --token_signing_key_file)");
    }
    ASSIGN_OR_RETURN(const ella::memory::storage::AccessTokenRecord record,
                     VerifySignedToken(secret, signing_key_));
    absl::ReaderMutexLock lock(&mu_);
    if (revoked_.contains(record.token_id())) {
      return absl::UnauthenticatedError(
          absl::StrCat("the bearer token ", record.token_id(), " is revoked"));
    }
    return FromRecord(record);
  }
  if (!absl::StartsWith(secret, kSecretPrefix)) {
    return absl::UnauthenticatedError("the bearer token is not an Ella Memory token");
  }
  const std::string hash = Sha256Hex(secret);
  absl::ReaderMutexLock lock(&mu_);
  const auto it = by_hash_.find(hash);
  if (it == by_hash_.end()) {
    return absl::UnauthenticatedError("the bearer token is unknown or revoked");
  }
  return it->second;
}

std::vector<AccessToken> AccessTokens::List() const {
  absl::ReaderMutexLock lock(&mu_);
  std::map<std::string, AccessToken> by_id;
  for (const auto& [hash, token] : by_hash_) by_id.emplace(token.token_id, token);
  std::vector<AccessToken> out;
  out.reserve(by_id.size());
  for (auto& [id, token] : by_id) out.push_back(std::move(token));
  return out;
}

std::vector<std::string> AccessTokens::RevokedIds() const {
  absl::ReaderMutexLock lock(&mu_);
  return {revoked_.begin(), revoked_.end()};
}

absl::StatusOr<bool> AccessTokens::Revoke(absl::string_view token_id, bool even_if_unknown,
                                          TimeMicros now) {
  absl::MutexLock lock(&mu_);
  auto it = by_hash_.begin();
  while (it != by_hash_.end() && it->second.token_id != token_id) ++it;
  const bool known = it != by_hash_.end();
  if (!known && !(even_if_unknown && signs())) {
    return absl::NotFoundError(absl::StrCat("token \"", token_id, "\" not found"));
  }
  if (!known && !IsTokenId(token_id)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "token_id: \"", token_id, "\" is not a token id (\"tok_\" and 16 hex digits)"));
  }
  rocksdb::WriteBatch batch;
  if (known) {
    batch.Delete(storage_->handle(Family::kMeta), absl::StrCat(kTokenKeyPrefix, it->first));
  }
  if (signs()) {
    ella::memory::storage::RevokedTokenRecord revoked;
    revoked.set_token_id(std::string(token_id));
    revoked.set_revoked_at_us(now);
    batch.Put(storage_->handle(Family::kMeta), absl::StrCat(kRevokedKeyPrefix, token_id),
              revoked.SerializeAsString());
  }
  RETURN_IF_ERROR(storage_->Write(batch));
  if (known) by_hash_.erase(it);
  if (signs()) revoked_.emplace(token_id);
  return known;
}

bool AccessTokens::HasAdmin() const {
  absl::ReaderMutexLock lock(&mu_);
  for (const auto& [hash, token] : by_hash_) {
    if (token.role == Role::kAdmin) return true;
  }
  return false;
}

}  // namespace ella::engine
