#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ella/client/memory_client.h"

namespace ella::client {

/// The calls that span agents, made on every shard of a deployment sharded by agent (README,
/// "Sharding by agent"): each shard is an independent ella-memory-server, and a proxy routes
/// each per-agent call to one of them by its x-ella-agent header. A call that names no agent
/// reaches one shard through the proxy, so these go to each shard's own address instead.
/// Shards are called one after the other; a failure names the shard.
class ShardFanout {
 public:
  /// One client per shard address, each with `base`'s token, TLS and deadline (its target
  /// ignored).
  ShardFanout(const std::vector<std::string>& shards, const ClientConfig& base);

  size_t size() const { return shards_.size(); }

  /// Every shard's agents, sorted by id. Fails when any shard does.
  absl::StatusOr<std::vector<v1::Agent>> ListAgents();

  /// A token made by the first shard. Every shard accepts it when they share a token signing
  /// key; FAILED_PRECONDITION when they do not (the token would work on one shard only, and is
  /// revoked again).
  absl::StatusOr<v1::CreateTokenResponse> CreateToken(const v1::CreateTokenRequest& request);

  /// The tokens every shard issued, by id, and every revocation any shard holds.
  absl::StatusOr<v1::ListTokensResponse> ListTokens();

  /// Records the revocation on every shard, whichever issued the token. NOT_FOUND when every
  /// shard answered and none issued it; a shard that cannot be reached fails the call, naming
  /// it: rerun the revocation, or SyncRevocations once the shard is back.
  absl::Status RevokeToken(const std::string& token_id);

  /// Copies every revocation any shard holds to the shards that lack it: a shard that was down
  /// during a revocation, or one added since. Returns the number of revocations copied.
  absl::StatusOr<size_t> SyncRevocations();

  /// An agent whose memory a rebalance moved (or would move).
  struct Move {
    std::string agent_id;
    size_t from_shard = 0;  ///< index in the shard list
    uint64_t events = 0;
    uint64_t archive_bytes = 0;  ///< 0 on a dry run
  };

  /// After the proxy's shard list changed (a shard added): moves every agent that the proxy
  /// now routes to another shard than the one holding it. An agent is moved when `proxy`
  /// answers NOT_FOUND for it while a shard lists it: its archive is exported from that shard,
  /// imported through the proxy (which routes it to its new shard), checked there, and only
  /// then deleted from the old shard. `dry_run` lists the moves and changes nothing. Stops at
  /// the first failure, naming the agent; agents moved until then stay moved, and a rerun goes
  /// on from there. FAILED_PRECONDITION, before anything moves, for an agent on two shards.
  absl::StatusOr<std::vector<Move>> Rebalance(MemoryClient& proxy, bool dry_run);

  /// A checkpoint of every shard, shard i written to `out_dir`/shard-i on its own machine (the
  /// directory `out_dir` must exist there).
  absl::StatusOr<std::vector<v1::CheckpointResponse>> Checkpoint(const std::string& out_dir);

 private:
  /// `status` of shard i, its message prefixed with the shard's index and address.
  absl::Status ShardError(size_t i, const absl::Status& status) const;

  std::vector<std::string> shards_;
  std::vector<std::unique_ptr<MemoryClient>> clients_;
};

}  // namespace ella::client
