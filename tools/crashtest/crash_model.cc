#include "crash_model.h"

#include "absl/strings/str_cat.h"

namespace ella::tools::crashtest {
namespace {

namespace v1 = ::ella::memory::v1;

int64_t Micros(const google::protobuf::Timestamp& t) {
  return t.seconds() * 1000000 + t.nanos() / 1000;
}

}  // namespace

CrashModel::CrashModel(std::vector<std::string> agents) : agents_(std::move(agents)) {
  for (const std::string& a : agents_) models_[a];
}

void CrashModel::AddAcknowledged(const std::string& agent,
                                 const std::vector<std::string>& descriptions,
                                 const std::vector<uint64_t>& ids, int64_t created_at_us) {
  std::lock_guard lock(mu_);
  AgentModel& m = models_[agent];
  for (size_t i = 0; i < ids.size() && i < descriptions.size(); ++i) {
    m.events[ids[i]] = Known{descriptions[i], created_at_us, Deleted::kNo};
  }
}

void CrashModel::AddUnacknowledged(const std::string& agent,
                                   std::vector<std::string> descriptions) {
  std::lock_guard lock(mu_);
  models_[agent].unacknowledged_batches.push_back(std::move(descriptions));
}

void CrashModel::DeleteAcknowledged(const std::string& agent, uint64_t id) {
  std::lock_guard lock(mu_);
  auto it = models_[agent].events.find(id);
  if (it != models_[agent].events.end()) it->second.deleted = Deleted::kYes;
  ++deletes_;
}

void CrashModel::DeleteUnacknowledged(const std::string& agent, uint64_t id) {
  std::lock_guard lock(mu_);
  auto it = models_[agent].events.find(id);
  if (it != models_[agent].events.end() && it->second.deleted == Deleted::kNo) {
    it->second.deleted = Deleted::kMaybe;
  }
}

void CrashModel::TouchAcknowledged(const std::string& agent, const std::vector<uint64_t>& ids,
                                   int64_t time_us) {
  std::lock_guard lock(mu_);
  for (uint64_t id : ids) models_[agent].last_touch[id] = time_us;
  touches_ += ids.size();
}

void CrashModel::TouchUnacknowledged(int64_t time_us) {
  std::lock_guard lock(mu_);
  unacknowledged_touches_.insert(time_us);
}

std::optional<uint64_t> CrashModel::PickLive(const std::string& agent, std::mt19937_64& rng) const {
  std::lock_guard lock(mu_);
  const AgentModel& m = models_.at(agent);
  if (m.events.empty()) return std::nullopt;
  // A random id at or after a random point: cheap, and good enough to spread deletes.
  const uint64_t last = m.events.rbegin()->first;
  auto it = m.events.lower_bound(std::uniform_int_distribution<uint64_t>(1, last)(rng));
  for (size_t tries = 0; tries < m.events.size(); ++tries, ++it) {
    if (it == m.events.end()) it = m.events.begin();
    if (it->second.deleted == Deleted::kNo) return it->first;
  }
  return std::nullopt;
}

std::vector<std::string> CrashModel::VerifyAndSettle(client::MemoryClient& client) {
  std::vector<std::string> violations;
  for (const std::string& agent : agents_) {
    std::vector<std::string> found = VerifyAgent(client, agent);
    violations.insert(violations.end(), found.begin(), found.end());
  }
  std::lock_guard lock(mu_);
  unacknowledged_touches_.clear();
  return violations;
}

std::vector<std::string> CrashModel::VerifyAgent(client::MemoryClient& client,
                                                 const std::string& agent) {
  std::vector<std::string> v;
  v1::ListEventsRequest request;
  request.set_agent_id(agent);
  absl::StatusOr<std::vector<v1::Event>> listed = client.ListEvents(request);
  if (!listed.ok()) return {absl::StrCat(agent, ": listing events: ", listed.status().ToString())};
  std::map<uint64_t, const v1::Event*> by_id;
  std::map<std::string, const v1::Event*> by_description;
  for (const v1::Event& e : *listed) {
    by_id[e.event_id()] = &e;
    by_description[e.description()] = &e;
  }

  std::lock_guard lock(mu_);
  AgentModel& m = models_[agent];
  // Batches that died with the server: all of their events or none.
  for (const std::vector<std::string>& batch : m.unacknowledged_batches) {
    size_t present = 0;
    for (const std::string& d : batch) present += by_description.count(d);
    if (present != 0 && present != batch.size()) {
      v.push_back(absl::StrCat(agent, ": an unacknowledged batch is half-present (", present,
                               " of ", batch.size(), " events)"));
    }
    if (present != batch.size()) continue;
    for (const std::string& d : batch) {
      const v1::Event* e = by_description[d];
      m.events[e->event_id()] = Known{d, Micros(e->created_at()), Deleted::kNo};
    }
  }
  m.unacknowledged_batches.clear();

  for (auto it = m.events.begin(); it != m.events.end();) {
    const uint64_t id = it->first;
    Known& k = it->second;
    const auto present = by_id.find(id);
    if (k.deleted == Deleted::kMaybe)
      k.deleted = present == by_id.end() ? Deleted::kYes : Deleted::kNo;
    if (k.deleted == Deleted::kYes) {
      if (present != by_id.end()) {
        v.push_back(absl::StrCat(agent, ": deleted event ", id, " is back"));
      }
      it = m.events.erase(it);  // gone for good; ids are never reused
      continue;
    }
    if (present == by_id.end()) {
      v.push_back(
          absl::StrCat(agent, ": acknowledged event ", id, " (", k.description, ") is lost"));
      ++it;
      continue;
    }
    if (present->second->description() != k.description) {
      v.push_back(absl::StrCat(agent, ": event ", id, " has description \"",
                               present->second->description(), "\", not \"", k.description, "\""));
    }
    // Last access: the last acknowledged touch (or creation), or a touch that died in flight.
    const auto touch = m.last_touch.find(id);
    const int64_t expected = touch != m.last_touch.end() ? touch->second : k.created_at_us;
    const int64_t actual = Micros(present->second->last_accessed_at());
    if (actual != expected) {
      if (actual > expected && unacknowledged_touches_.count(actual) != 0) {
        m.last_touch[id] = actual;
      } else {
        v.push_back(absl::StrCat(agent, ": event ", id, " was last accessed at ", actual,
                                 "us, expected ", expected, "us"));
      }
    }
    ++it;
  }
  for (const v1::Event& e : *listed) {
    if (m.events.count(e.event_id()) == 0) {
      v.push_back(absl::StrCat(agent, ": event ", e.event_id(), " (", e.description(),
                               ") was never written"));
    }
  }
  absl::StatusOr<v1::Agent> info = client.GetAgent(agent);
  if (!info.ok()) {
    v.push_back(absl::StrCat(agent, ": ", info.status().ToString()));
  } else if (info->event_count() != listed->size()) {
    v.push_back(absl::StrCat(agent, ": event_count ", info->event_count(), " but ", listed->size(),
                             " events listed"));
  }
  return v;
}

size_t CrashModel::acknowledged_events() const {
  std::lock_guard lock(mu_);
  size_t n = 0;
  for (const auto& [agent, m] : models_) n += m.events.size();
  return n;
}

size_t CrashModel::acknowledged_deletes() const {
  std::lock_guard lock(mu_);
  return deletes_;
}

size_t CrashModel::acknowledged_touches() const {
  std::lock_guard lock(mu_);
  return touches_;
}

}  // namespace ella::tools::crashtest
