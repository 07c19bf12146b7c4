// Lockstep over many clients: the world advances when every joined agent has acted for the
// current step, or when the per-step deadline (counted from the step's first action) passes;
// agents that did not act continue their motion or wait. Independent of the transport.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "world.h"

namespace ella::sim {

class Lockstep {
 public:
  struct Config {
    absl::Duration step_deadline = absl::Seconds(10);  ///< ZeroDuration(): wait for everyone
  };
  // Called after each step with the world write-locked (it may start an evaluation: goals, the
  // clock); returning true stops the world (an evaluation ended) until Reset.
  using AfterStep = std::function<bool(World&)>;

  Lockstep(World* world, const Config& config, AfterStep after_step);

  absl::Status Join(int agent);   ///< ALREADY_EXISTS if joined
  absl::Status Leave(int agent);  ///< NOT_FOUND if not joined
  bool Joined(int agent) const;
  std::vector<bool> JoinedAgents() const;  ///< per agent index, as Joined
  // Records the agent's action for the current step and blocks until the world has advanced
  // past it. FAILED_PRECONDITION: not joined, already acted this step, or the world stopped.
  absl::StatusOr<int64_t> Act(int agent, const Action& action);
  // Speech the agent heard since it last asked.
  std::vector<SpeechEvent> TakeHeard(int agent);

  // fn(const World&) with no step in progress; many readers at once.
  template <typename F>
  auto Read(F fn) const {
    std::shared_lock lock(world_mu_);
    return fn(static_cast<const World&>(*world_));
  }
  // fn(World&) exclusively, e.g. Reset or goal changes. `restart` clears pending actions, wakes
  // waiting clients and restarts the world after a stop.
  template <typename F>
  auto Write(F fn, bool restart = false) {
    std::unique_lock lock(mu_);
    std::unique_lock world_lock(world_mu_);
    if (restart) Restart();
    return fn(*world_);
  }
  bool stopped() const;
  int pending_actions() const;  ///< actions submitted for the current step
  // Stops the world for good and releases every waiting client (shutting down).
  void Halt();

 private:
  void AdvanceLocked();  ///< mu_ held
  void Restart();        ///< mu_ and world_mu_ held

  World* world_;
  Config config_;
  AfterStep after_step_;
  mutable std::mutex mu_;  ///< before world_mu_
  std::condition_variable cv_;
  mutable std::shared_mutex world_mu_;
  std::vector<bool> joined_;
  std::vector<std::optional<Action>> pending_;
  std::vector<std::vector<SpeechEvent>> heard_;
  int joined_count_ = 0;
  int submitted_ = 0;
  uint64_t generation_ = 0;  ///< advances on every step and restart
  absl::Time deadline_;
  bool stopped_ = false;
};

}  // namespace ella::sim
