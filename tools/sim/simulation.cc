#include "simulation.h"

#include <fstream>

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"

namespace ella::sim {

Simulation::Simulation(Town town, Config config)
    : config_(std::move(config)), world_(std::move(town), config_.world), renderer_(world_) {
  RestoreInitialState(world_);
  if (config_.scenario && config_.scenario_start_step <= 0) BeginScenario(world_);
  cameras_.assign(world_.agents().size(), config_.camera);
  lockstep_ = std::make_unique<Lockstep>(&world_, config_.lockstep,
                                         [this](World& w) { return AfterStep(w); });
}

void Simulation::RestoreInitialState(World& world) {
  if (config_.initial_state) status_ = world.Restore(*config_.initial_state);
}

absl::Status Simulation::SaveState(const std::string& path) const {
  return SaveWorldState(lockstep_->Read([](const World& w) { return w.State(); }), path);
}

void Simulation::BeginScenario(World& world) {
  if (config_.scenario_next_morning) {
    const absl::CivilSecond start(absl::ToCivilSecond(world.start_time(), absl::UTCTimeZone()));
    const absl::CivilDay next_day =
        absl::CivilDay(absl::ToCivilDay(world.Now(), absl::UTCTimeZone())) + 1;
    const absl::Time morning =
        absl::FromCivil(absl::CivilSecond(next_day.year(), next_day.month(), next_day.day(),
                                          start.hour(), start.minute(), start.second()),
                        absl::UTCTimeZone());
    world.SkipClockTo(morning);
  }
  ApplyScenarioGoals(*config_.scenario, world);
  monitor_ = std::make_unique<ScenarioMonitor>(*config_.scenario, world);
}

bool Simulation::AfterStep(World& world) {
  if (config_.scenario && !monitor_ && world.steps() >= config_.scenario_start_step) {
    BeginScenario(world);
  }
  if (!monitor_) return false;
  monitor_->AfterStep(world);
  if (!monitor_->Finished(world)) return false;
  if (!config_.report_path.empty()) {
    std::ofstream out(config_.report_path);
    out << monitor_->ReportJson(world) << "\n";
  }
  return true;
}

absl::StatusOr<int> Simulation::AgentIndex(const std::string& agent) const {
  if (agent.empty()) return absl::InvalidArgumentError("agent_name: empty");
  const int index = world_.town().FindCharacter(agent);
  if (index < 0) return absl::NotFoundError(absl::StrCat("agent_name: no character named ", agent));
  return index;
}

Observation Simulation::Observe(int agent) {
  CameraConfig camera;
  {
    std::lock_guard lock(cameras_mu_);
    camera = cameras_[agent];
  }
  Observation obs = lockstep_->Read([&](const World& w) {
    Observation o;
    o.frame = renderer_.Render(agent, camera);
    if (camera.segmentation) o.labels = renderer_.Labels(o.frame);
    o.state = w.agents()[agent];
    o.state.heard.clear();
    o.place = o.state.place >= 0 ? w.town().places[o.state.place].name : "";
    const int building = w.CurrentBuilding(agent);
    o.building = building >= 0 ? w.town().buildings[building].name : "";
    for (int p : w.AccessiblePlaces(agent)) o.accessible_places.push_back(w.town().places[p].name);
    o.time = World::FormatTime(w.Now());
    o.steps = w.steps();
    return o;
  });
  obs.heard = lockstep_->TakeHeard(agent);
  return obs;
}

absl::StatusOr<Observation> Simulation::Join(const std::string& agent, const CameraConfig& camera) {
  ASSIGN_OR_RETURN(int index, AgentIndex(agent));
  RETURN_IF_ERROR(ValidateCamera(camera));
  RETURN_IF_ERROR(lockstep_->Join(index));
  {
    std::lock_guard lock(cameras_mu_);
    cameras_[index] = camera;
  }
  return Observe(index);
}

absl::StatusOr<Observation> Simulation::Step(const std::string& agent, const Action& action) {
  ASSIGN_OR_RETURN(int index, AgentIndex(agent));
  RETURN_IF_ERROR(ValidateAction(action, config_.world));
  if (absl::StatusOr<int64_t> step = lockstep_->Act(index, action); !step.ok())
    return step.status();
  return Observe(index);
}

absl::Status Simulation::Leave(const std::string& agent) {
  ASSIGN_OR_RETURN(int index, AgentIndex(agent));
  return lockstep_->Leave(index);
}

int64_t Simulation::Reset() {
  return lockstep_->Write(
      [&](World& w) {
        w.Reset();
        RestoreInitialState(w);
        monitor_.reset();
        if (config_.scenario && config_.scenario_start_step <= 0) BeginScenario(w);
        return w.steps();
      },
      /*restart=*/true);
}

Character Simulation::CharacterNow(const World& w, int agent) const {
  Character c = w.town().characters[agent];
  c.community_goal = w.agents()[agent].community_goal;
  c.cash = w.agents()[agent].cash;
  return c;
}

absl::StatusOr<Character> Simulation::GetCharacter(const std::string& agent) const {
  ASSIGN_OR_RETURN(int index, AgentIndex(agent));
  return lockstep_->Read([&](const World& w) { return CharacterNow(w, index); });
}

absl::StatusOr<Character> Simulation::SetCommunityGoal(const std::string& agent,
                                                       const std::string& goal) {
  ASSIGN_OR_RETURN(int index, AgentIndex(agent));
  if (goal.size() > 4000) return absl::InvalidArgumentError("community_goal: at most 4000 bytes");
  return lockstep_->Write([&](World& w) {
    w.SetCommunityGoal(index, goal);
    return CharacterNow(w, index);
  });
}

std::string Simulation::TownJson() const { return TownToJson(world_.town()); }

std::string Simulation::ReportJson() const {
  return lockstep_->Read(
      [&](const World& w) { return monitor_ ? monitor_->ReportJson(w) : std::string(); });
}

absl::StatusOr<bool> Simulation::WritePartialReport() const {
  if (!monitor_ || config_.report_path.empty()) return false;
  const std::string report = lockstep_->Read([&](const World& w) {
    return monitor_->Finished(w) ? std::string() : monitor_->ReportJson(w, /*partial=*/true);
  });
  if (report.empty()) return false;  // the finished report is already written
  std::ofstream out(config_.report_path);
  out << report << "\n";
  if (!out) return absl::UnavailableError("cannot write " + config_.report_path);
  return true;
}

bool Simulation::ScenarioFinished() const {
  return lockstep_->Read([&](const World& w) { return monitor_ && monitor_->Finished(w); });
}

}  // namespace ella::sim
