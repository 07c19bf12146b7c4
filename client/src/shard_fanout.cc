#include "ella/client/shard_fanout.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ella/base/status_macros.h"

namespace ella::client {

ShardFanout::ShardFanout(const std::vector<std::string>& shards, const ClientConfig& base)
    : shards_(shards) {
  for (const std::string& address : shards_) {
    ClientConfig config = base;
    config.target = address;
    clients_.push_back(std::make_unique<MemoryClient>(config));
  }
}

absl::Status ShardFanout::ShardError(size_t i, const absl::Status& status) const {
  return absl::Status(status.code(),
                      absl::StrCat("shard ", i, " (", shards_[i], "): ", status.message()));
}

absl::StatusOr<std::vector<v1::Agent>> ShardFanout::ListAgents() {
  std::vector<v1::Agent> all;
  for (size_t i = 0; i < clients_.size(); ++i) {
    absl::StatusOr<std::vector<v1::Agent>> agents = clients_[i]->ListAgents();
    if (!agents.ok()) return ShardError(i, agents.status());
    all.insert(all.end(), agents->begin(), agents->end());
  }
  std::sort(all.begin(), all.end(),
            [](const v1::Agent& a, const v1::Agent& b) { return a.agent_id() < b.agent_id(); });
  return all;
}

absl::StatusOr<v1::CreateTokenResponse> ShardFanout::CreateToken(
    const v1::CreateTokenRequest& request) {
  if (clients_.empty()) return absl::InvalidArgumentError("shards: none given");
  absl::StatusOr<v1::CreateTokenResponse> created = clients_[0]->CreateToken(request);
  if (!created.ok()) return ShardError(0, created.status());
  if (!absl::StartsWith(created->secret(), "ellas_")) {
    (void)clients_[0]->RevokeToken(created->token().token_id());
    return absl::FailedPreconditionError(
        absl::StrCat("shard 0 (", shards_[0],
                     ") issued a plain token, valid on that shard only: start every "
                     "shard with the same --token_signing_key_file"));
  }
  return created;
}

absl::StatusOr<v1::ListTokensResponse> ShardFanout::ListTokens() {
  std::map<std::string, v1::AccessToken> tokens;
  std::set<std::string> revoked;
  for (size_t i = 0; i < clients_.size(); ++i) {
    absl::StatusOr<v1::ListTokensResponse> listed =
        clients_[i]->ListTokens(v1::ListTokensRequest());
    if (!listed.ok()) return ShardError(i, listed.status());
    for (const v1::AccessToken& t : listed->tokens()) tokens.emplace(t.token_id(), t);
    revoked.insert(listed->revoked_token_ids().begin(), listed->revoked_token_ids().end());
  }
  v1::ListTokensResponse merged;
  for (auto& [id, token] : tokens) *merged.add_tokens() = std::move(token);
  for (const std::string& id : revoked) merged.add_revoked_token_ids(id);
  return merged;
}

absl::Status ShardFanout::RevokeToken(const std::string& token_id) {
  v1::RevokeTokenRequest request;
  request.set_token_id(token_id);
  request.set_even_if_unknown(true);
  bool known = false;
  std::vector<std::string> failures;
  absl::Status first_failure;
  for (size_t i = 0; i < clients_.size(); ++i) {
    absl::StatusOr<v1::RevokeTokenResponse> revoked = clients_[i]->RevokeToken(request);
    if (revoked.ok()) {
      known = known || revoked->known();
      continue;
    }
    // Only a shard without a signing key answers NOT_FOUND here; the token is not its.
    if (absl::IsNotFound(revoked.status())) continue;
    // A malformed id is refused by every shard alike: once is enough to say so.
    if (absl::IsInvalidArgument(revoked.status())) return ShardError(i, revoked.status());
    if (first_failure.ok()) first_failure = revoked.status();
    failures.push_back(ShardError(i, revoked.status()).ToString());
  }
  if (!failures.empty()) {
    return absl::Status(
        first_failure.code(),
        absl::StrCat("the revocation of ", token_id, " did not reach every shard (",
                     absl::StrJoin(failures, "; "),
                     "); rerun it, or run `ellactl --shards ... admin tokens sync` once they are "
                     "back: until then the token still works on them"));
  }
  if (!known) {
    return absl::NotFoundError(absl::StrCat("token \"", token_id, "\" was issued by no shard (",
                                            "its revocation is recorded anyway)"));
  }
  return absl::OkStatus();
}

absl::StatusOr<size_t> ShardFanout::SyncRevocations() {
  std::vector<std::set<std::string>> held(clients_.size());
  std::set<std::string> all;
  for (size_t i = 0; i < clients_.size(); ++i) {
    absl::StatusOr<v1::ListTokensResponse> listed =
        clients_[i]->ListTokens(v1::ListTokensRequest());
    if (!listed.ok()) return ShardError(i, listed.status());
    held[i].insert(listed->revoked_token_ids().begin(), listed->revoked_token_ids().end());
    all.insert(held[i].begin(), held[i].end());
  }
  size_t copied = 0;
  for (size_t i = 0; i < clients_.size(); ++i) {
    for (const std::string& id : all) {
      if (held[i].contains(id)) continue;
      v1::RevokeTokenRequest request;
      request.set_token_id(id);
      request.set_even_if_unknown(true);
      absl::StatusOr<v1::RevokeTokenResponse> revoked = clients_[i]->RevokeToken(request);
      if (!revoked.ok()) return ShardError(i, revoked.status());
      ++copied;
    }
  }
  return copied;
}

namespace {

/// Bytes read from the spooled archive per ImportAgent message.
constexpr size_t kImportChunkBytes = 1u << 20;

/// Copies one agent's archive from `from` into the server `to` routes it to, through a
/// temporary file (an archive can be larger than memory). Returns the archive's size.
absl::StatusOr<uint64_t> CopyAgent(MemoryClient& from, MemoryClient& to,
                                   const std::string& agent_id) {
  std::unique_ptr<FILE, int (*)(FILE*)> spool(std::tmpfile(), &std::fclose);
  if (spool == nullptr) return absl::InternalError("cannot create a temporary file");
  uint64_t bytes = 0;
  RETURN_IF_ERROR(from.ExportAgent(agent_id, [&](const std::string& chunk) {
    bytes += chunk.size();
    return std::fwrite(chunk.data(), 1, chunk.size(), spool.get()) == chunk.size()
               ? absl::OkStatus()
               : absl::InternalError("writing the temporary archive failed");
  }));
  std::rewind(spool.get());
  RETURN_IF_ERROR(to.ImportAgent(false, [&](std::string& chunk) -> absl::StatusOr<bool> {
                      chunk.resize(kImportChunkBytes);
                      chunk.resize(std::fread(chunk.data(), 1, chunk.size(), spool.get()));
                      if (std::ferror(spool.get())) {
                        return absl::InternalError("reading the temporary archive failed");
                      }
                      return !chunk.empty();
                    }).status());
  return bytes;
}

}  // namespace

absl::StatusOr<std::vector<ShardFanout::Move>> ShardFanout::Rebalance(MemoryClient& proxy,
                                                                      bool dry_run) {
  std::vector<Move> moves;
  std::map<std::string, size_t> holder;
  for (size_t i = 0; i < clients_.size(); ++i) {
    absl::StatusOr<std::vector<v1::Agent>> agents = clients_[i]->ListAgents();
    if (!agents.ok()) return ShardError(i, agents.status());
    for (const v1::Agent& agent : *agents) {
      const auto [it, first] = holder.emplace(agent.agent_id(), i);
      if (!first) {
        return absl::FailedPreconditionError(absl::StrCat(
            "agent \"", agent.agent_id(), "\" is on shard ", it->second, " (", shards_[it->second],
            ") and shard ", i, " (", shards_[i],
            "), as an interrupted move leaves it: delete the copy the proxy does not route to, "
            "then rerun"));
      }
      absl::StatusOr<v1::Agent> routed = proxy.GetAgent(agent.agent_id());
      if (routed.ok()) continue;
      if (!absl::IsNotFound(routed.status())) {
        return absl::Status(routed.status().code(),
                            absl::StrCat("agent \"", agent.agent_id(),
                                         "\" through the proxy: ", routed.status().message()));
      }
      moves.push_back(Move{agent.agent_id(), i, agent.event_count(), 0});
    }
  }
  if (dry_run) return moves;
  for (Move& move : moves) {
    const auto failed = [&](const absl::Status& status) {
      return absl::Status(
          status.code(),
          absl::StrCat("moving agent \"", move.agent_id, "\" from shard ", move.from_shard, " (",
                       shards_[move.from_shard], "): ", status.message()));
    };
    absl::StatusOr<uint64_t> bytes = CopyAgent(*clients_[move.from_shard], proxy, move.agent_id);
    if (!bytes.ok()) return failed(bytes.status());
    move.archive_bytes = *bytes;
    // The old copy goes only once the new one answers with every event.
    absl::StatusOr<v1::Agent> moved = proxy.GetAgent(move.agent_id);
    if (!moved.ok()) return failed(moved.status());
    if (moved->event_count() != move.events) {
      return failed(
          absl::DataLossError(absl::StrCat("the new copy has ", moved->event_count(),
                                           " events, not ", move.events, "; the old one is kept")));
    }
    if (absl::Status deleted = clients_[move.from_shard]->DeleteAgent(move.agent_id);
        !deleted.ok()) {
      return failed(deleted);
    }
  }
  return moves;
}

absl::StatusOr<std::vector<v1::CheckpointResponse>> ShardFanout::Checkpoint(
    const std::string& out_dir) {
  std::vector<v1::CheckpointResponse> done;
  for (size_t i = 0; i < clients_.size(); ++i) {
    absl::StatusOr<v1::CheckpointResponse> written =
        clients_[i]->Checkpoint(absl::StrCat(out_dir, "/shard-", i));
    if (!written.ok()) return ShardError(i, written.status());
    done.push_back(*std::move(written));
  }
  return done;
}

}  // namespace ella::client
