#include "lockstep.h"

#include "absl/strings/str_cat.h"

namespace ella::sim {

Lockstep::Lockstep(World* world, const Config& config, AfterStep after_step)
    : world_(world), config_(config), after_step_(std::move(after_step)) {
  const size_t n = world_->agents().size();
  joined_.assign(n, false);
  pending_.assign(n, std::nullopt);
  heard_.assign(n, {});
}

absl::Status Lockstep::Join(int agent) {
  std::lock_guard lock(mu_);
  if (joined_[agent]) return absl::AlreadyExistsError("agent_name: already joined");
  joined_[agent] = true;
  heard_[agent].clear();
  ++joined_count_;
  return absl::OkStatus();
}

absl::Status Lockstep::Leave(int agent) {
  std::lock_guard lock(mu_);
  if (!joined_[agent]) return absl::NotFoundError("agent_name: not joined");
  joined_[agent] = false;
  --joined_count_;
  if (pending_[agent]) {
    pending_[agent].reset();
    --submitted_;
  }
  // The others may have been waiting only for this agent.
  if (submitted_ > 0 && submitted_ == joined_count_) AdvanceLocked();
  return absl::OkStatus();
}

bool Lockstep::Joined(int agent) const {
  std::lock_guard lock(mu_);
  return joined_[agent];
}

std::vector<bool> Lockstep::JoinedAgents() const {
  std::lock_guard lock(mu_);
  return joined_;
}

bool Lockstep::stopped() const {
  std::lock_guard lock(mu_);
  return stopped_;
}

absl::StatusOr<int64_t> Lockstep::Act(int agent, const Action& action) {
  std::unique_lock lock(mu_);
  if (!joined_[agent]) return absl::FailedPreconditionError("agent_name: join first");
  if (stopped_)
    return absl::FailedPreconditionError("the evaluation has finished; Reset to run again");
  if (pending_[agent])
    return absl::FailedPreconditionError(
        absl::StrCat("already acted in step ", world_->steps(), "; wait for its observation"));
  pending_[agent] = action;
  if (++submitted_ == 1) deadline_ = absl::Now() + config_.step_deadline;
  const uint64_t generation = generation_;
  if (submitted_ == joined_count_) {
    AdvanceLocked();
  } else {
    const bool timed = config_.step_deadline > absl::ZeroDuration();
    while (generation_ == generation) {
      if (!timed) {
        cv_.wait(lock);
      } else if (cv_.wait_until(lock, absl::ToChronoTime(deadline_)) == std::cv_status::timeout &&
                 generation_ == generation) {
        AdvanceLocked();
      }
    }
  }
  return world_->steps();
}

std::vector<SpeechEvent> Lockstep::TakeHeard(int agent) {
  std::lock_guard lock(mu_);
  return std::exchange(heard_[agent], {});
}

void Lockstep::AdvanceLocked() {
  {
    std::unique_lock world_lock(world_mu_);
    std::vector<Action> actions(pending_.size());
    for (size_t i = 0; i < pending_.size(); ++i)
      if (pending_[i]) actions[i] = *pending_[i];
    world_->Step(actions);
    for (size_t i = 0; i < heard_.size(); ++i)
      if (joined_[i])
        heard_[i].insert(heard_[i].end(), world_->agents()[i].heard.begin(),
                         world_->agents()[i].heard.end());
    if (after_step_ && after_step_(*world_)) stopped_ = true;
  }
  pending_.assign(pending_.size(), std::nullopt);
  submitted_ = 0;
  ++generation_;
  cv_.notify_all();
}

int Lockstep::pending_actions() const {
  std::lock_guard lock(mu_);
  return submitted_;
}

void Lockstep::Halt() {
  std::lock_guard lock(mu_);
  stopped_ = true;
  ++generation_;
  cv_.notify_all();
}

void Lockstep::Restart() {
  pending_.assign(pending_.size(), std::nullopt);
  for (auto& h : heard_) h.clear();
  submitted_ = 0;
  stopped_ = false;
  ++generation_;
  cv_.notify_all();
}

}  // namespace ella::sim
