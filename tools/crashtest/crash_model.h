#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "ella/client/memory_client.h"

namespace ella::tools::crashtest {

/// What the clients were told, and what they were not told (calls that died with the server),
/// per agent; after a restart, Verify checks the recovered database against it. Thread-safe.
class CrashModel {
 public:
  explicit CrashModel(std::vector<std::string> agents);

  const std::vector<std::string>& agents() const { return agents_; }

  // ---- What the client threads record.
  void AddAcknowledged(const std::string& agent, const std::vector<std::string>& descriptions,
                       const std::vector<uint64_t>& ids, int64_t created_at_us);
  void AddUnacknowledged(const std::string& agent, std::vector<std::string> descriptions);
  void DeleteAcknowledged(const std::string& agent, uint64_t id);
  void DeleteUnacknowledged(const std::string& agent, uint64_t id);
  /// A retrieval at `time_us` that touched `ids` (acknowledged) or may have touched anything.
  void TouchAcknowledged(const std::string& agent, const std::vector<uint64_t>& ids,
                         int64_t time_us);
  void TouchUnacknowledged(int64_t time_us);
  /// An acknowledged, undeleted id to delete; nullopt when there is none.
  std::optional<uint64_t> PickLive(const std::string& agent, std::mt19937_64& rng) const;

  // ---- After a restart.
  /// Every violation found (empty: the recovered state is one the acknowledgements allow), and
  /// the model settled to what was recovered: calls that died either happened or did not.
  std::vector<std::string> VerifyAndSettle(client::MemoryClient& client);

  size_t acknowledged_events() const;
  size_t acknowledged_deletes() const;
  size_t acknowledged_touches() const;

 private:
  enum class Deleted { kNo, kYes, kMaybe };
  struct Known {
    std::string description;
    int64_t created_at_us = 0;
    Deleted deleted = Deleted::kNo;
  };
  struct AgentModel {
    std::map<uint64_t, Known> events;
    std::vector<std::vector<std::string>> unacknowledged_batches;
    std::map<uint64_t, int64_t> last_touch;  ///< acknowledged touches, by id (known or not)
  };

  std::vector<std::string> VerifyAgent(client::MemoryClient& client, const std::string& agent);

  std::vector<std::string> agents_;
  mutable std::mutex mu_;
  std::map<std::string, AgentModel> models_;
  std::set<int64_t> unacknowledged_touches_;
  size_t deletes_ = 0, touches_ = 0;
};

}  // namespace ella::tools::crashtest
