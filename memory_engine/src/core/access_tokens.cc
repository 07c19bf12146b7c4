#include "ella/engine/core/access_tokens.h"

#include <openssl/evp.h>
#include <openssl/rand.h>

#include <mutex>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/rocks_storage.h"
#include "ella/base/status_macros.h"
#include "ella/memory/storage/records.pb.h"

namespace ella::engine {
namespace {

constexpr char kTokenKeyPrefix[] = "token/";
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

AccessTokens::AccessTokens(RocksStorage* storage) : storage_(storage) {}

absl::Status AccessTokens::Load() {
  absl::MutexLock lock(&mu_);
  by_hash_.clear();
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
  return FromRocks(it->status(), "reading access tokens");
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
  absl::StatusOr<std::string> id = RandomHex(8);
  absl::StatusOr<std::string> secret_hex = RandomHex(kSecretBytes);
  if (!id.ok()) return id.status();
  if (!secret_hex.ok()) return secret_hex.status();
  AccessToken token{absl::StrCat("tok_", *id), std::string(name), role, std::move(agent_ids), now};
  const std::string secret = absl::StrCat(kSecretPrefix, *secret_hex);
  const std::string hash = Sha256Hex(secret);

  ella::memory::storage::AccessTokenRecord record;
  record.set_token_id(token.token_id);
  record.set_name(token.name);
  record.set_role(static_cast<int>(role));
  for (const std::string& a : token.agent_ids) record.add_agent_ids(a);
  record.set_created_at_us(now);
  absl::MutexLock lock(&mu_);
  rocksdb::WriteBatch batch;
  batch.Put(storage_->handle(Family::kMeta), absl::StrCat(kTokenKeyPrefix, hash),
            record.SerializeAsString());
  RETURN_IF_ERROR(storage_->Write(batch));
  by_hash_.emplace(hash, token);
  return std::pair{std::move(token), secret};
}

absl::StatusOr<AccessToken> AccessTokens::Authenticate(absl::string_view secret) const {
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

absl::Status AccessTokens::Revoke(absl::string_view token_id) {
  absl::MutexLock lock(&mu_);
  for (auto it = by_hash_.begin(); it != by_hash_.end(); ++it) {
    if (it->second.token_id != token_id) continue;
    rocksdb::WriteBatch batch;
    batch.Delete(storage_->handle(Family::kMeta), absl::StrCat(kTokenKeyPrefix, it->first));
    RETURN_IF_ERROR(storage_->Write(batch));
    by_hash_.erase(it);
    return absl::OkStatus();
  }
  return absl::NotFoundError(absl::StrCat("token \"", token_id, "\" not found"));
}

bool AccessTokens::HasAdmin() const {
  absl::ReaderMutexLock lock(&mu_);
  for (const auto& [hash, token] : by_hash_) {
    if (token.role == Role::kAdmin) return true;
  }
  return false;
}

}  // namespace ella::engine
