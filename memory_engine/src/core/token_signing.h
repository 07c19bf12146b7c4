#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/memory/storage/records.pb.h"

namespace ella::engine {

/// Signed bearer tokens: "ellas_" + base64url(AccessTokenRecord) + "." + base64url(HMAC-SHA256
/// of the record under the shared key). Every server holding the key verifies them without a
/// lookup, so a token issued by one shard works on all of them.
inline constexpr char kSignedSecretPrefix[] = "ellas_";
/// The largest record a signed token carries: the secret travels in a request header, and
/// gRPC proxies limit those to 8 KiB by default.
inline constexpr size_t kMaxSignedRecordBytes = 3072;
/// Shortest signing key accepted: 256 bits.
inline constexpr size_t kMinSigningKeyBytes = 32;

/// The secret for a record; INVALID_ARGUMENT naming agent_ids when the record is over
/// kMaxSignedRecordBytes.
absl::StatusOr<std::string> SignToken(const ella::memory::storage::AccessTokenRecord& record,
                                      absl::string_view key);

/// The record a signed secret carries; UNAUTHENTICATED when it is malformed or its signature
/// does not match `key`.
absl::StatusOr<ella::memory::storage::AccessTokenRecord> VerifySignedToken(absl::string_view secret,
                                                                           absl::string_view key);

}  // namespace ella::engine
