#include "core/token_signing.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace ella::engine {
namespace {

std::string Hmac(absl::string_view payload, absl::string_view key) {
  unsigned char mac[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()),
       reinterpret_cast<const unsigned char*>(payload.data()), payload.size(), mac, &length);
  return std::string(reinterpret_cast<const char*>(mac), length);
}

}  // namespace

absl::StatusOr<std::string> SignToken(const ella::memory::storage::AccessTokenRecord& record,
                                      absl::string_view key) {
  const std::string payload = record.SerializeAsString();
  if (payload.size() > kMaxSignedRecordBytes) {
    return absl::InvalidArgumentError(absl::StrCat(
        "agent_ids: a signed token carries its agent ids and name, here ", payload.size(),
        " bytes, over the limit of ", kMaxSignedRecordBytes,
        " (the secret travels in a request header); list fewer agents, or give an observer "
        "token no agent to let it read every agent"));
  }
  return absl::StrCat(kSignedSecretPrefix, absl::WebSafeBase64Escape(payload), ".",
                      absl::WebSafeBase64Escape(Hmac(payload, key)));
}

absl::StatusOr<ella::memory::storage::AccessTokenRecord> VerifySignedToken(absl::string_view secret,
                                                                           absl::string_view key) {
  const auto malformed = [] {
    return absl::UnauthenticatedError("the bearer token is not a well-formed signed token");
  };
  if (!absl::StartsWith(secret, kSignedSecretPrefix)) return malformed();
  secret.remove_prefix(sizeof(kSignedSecretPrefix) - 1);
  const size_t dot = secret.find('.');
  if (dot == absl::string_view::npos) return malformed();
  std::string payload, mac;
  if (!absl::WebSafeBase64Unescape(secret.substr(0, dot), &payload) ||
      !absl::WebSafeBase64Unescape(secret.substr(dot + 1), &mac) ||
      payload.size() > kMaxSignedRecordBytes) {
    return malformed();
  }
  const std::string expected = Hmac(payload, key);
  // Constant time, so the comparison leaks nothing about the right signature.
  if (mac.size() != expected.size() ||
      CRYPTO_memcmp(mac.data(), expected.data(), mac.size()) != 0) {
    return absl::UnauthenticatedError(
        "the bearer token's signature does not match this server's token signing key (signed "
        "by another deployment, or the key was changed)");
  }
  ella::memory::storage::AccessTokenRecord record;
  if (!record.ParseFromString(payload) || record.role() < 1 || record.role() > 3) {
    return malformed();
  }
  return record;
}

}  // namespace ella::engine
