#include "ella/agent/agent.h"

#include <spdlog/spdlog.h>

#include "absl/strings/match.h"
#include "absl/strings/str_join.h"
#include "agent_impl.h"
#include "backbones/rules_errands.h"
#include "ella/base/status_macros.h"
#include "ella/client/spatial_requests.h"
#include "ella/perception/voxel_merge.h"
#include "memory_views.h"

namespace ella::agent {
namespace {

const absl::TimeZone kTownZone = absl::UTCTimeZone();  // the simulator's clock has no zone
/// Asked memory for a place it did not know: ask again after this long.
constexpr absl::Duration kAskAgainAfter = absl::Minutes(10);

sim::v1::Action Wait() {
  sim::v1::Action a;
  a.mutable_wait();
  return a;
}

client::ClientConfig MemoryClientConfig(const AgentConfig& c) {
  client::ClientConfig out;
  out.target = c.memory_target;
  out.token = c.token;
  return out;
}

SimLinkConfig SimConfig(const AgentConfig& c) {
  SimLinkConfig out;
  out.target = c.sim_target;
  out.agent_name = c.name;
  out.camera.set_width(c.camera_width);
  out.camera.set_height(c.camera_height);
  out.camera.set_rgb(true);
  out.camera.set_depth(true);
  out.camera.set_segmentation(true);
  out.retry.give_up_after = c.give_up_after;
  return out;
}

RetryPolicy Retry(const AgentConfig& c) {
  RetryPolicy out;
  out.give_up_after = c.give_up_after;
  return out;
}

}  // namespace

Agent::Impl::Impl(const AgentConfig& config, std::unique_ptr<Backbone> backbone,
                  const std::atomic<bool>* stop)
    : config_(config),
      stop_(stop),
      backbone_(std::move(backbone)),
      client_(MemoryClientConfig(config)),
      memory_(&client_, Retry(config), stop),
      sim_(SimConfig(config), stop),
      perception_(PerceptionConfig{}),
      navigator_(
          config.name,
          [this](const v1::PlanPathRequest& r) {
            SendVoxels();  // the plan sees every frame so far
            return memory_.Call("PlanPath", &client::MemoryClient::PlanPath, r);
          },
          NavigatorConfig{.heuristic_weight = config.heuristic_weight}) {}

absl::Status Agent::Impl::Start() {
  absl::StatusOr<sim::v1::JoinResponse> joined = sim_.Join();
  if (!joined.ok()) {
    return absl::Status(joined.status().code(),
                        absl::StrCat("joining the simulator at ", config_.sim_target, " as \"",
                                     config_.name, "\": ", joined.status().message()));
  }
  observation_ = joined->observation();
  absl::StatusOr<std::string> town = sim_.GetTownJson();
  if (!town.ok()) return town.status();
  absl::StatusOr<Seed> seed = SeedOf(joined->character(), *town);
  if (!seed.ok()) return seed.status();
  seed_ = *std::move(seed);
  for (const PlaceLocation& p : seed_.places) places_[p.name] = p;
  recall_ = std::make_unique<Recall>(config_.name, &character_, &memory_, backbone_.get(),
                                     config_.recall, seed_.facts);
  MemoryWriterConfig writer;
  writer.images = config_.images && config_.recall.mode == MemoryMode::kElla;
  writer_ = std::make_unique<MemoryWriter>(config_.name, writer);

  absl::StatusOr<absl::Time> now = SimTimeOf(observation_);
  if (!now.ok()) return now.status();
  v1::CreateAgentRequest create;
  create.set_agent_id(config_.name);
  create.set_display_name(config_.name);
  (*create.mutable_profile())["memory_mode"] = MemoryModeName(config_.recall.mode);
  absl::StatusOr<v1::Agent> created =
      memory_.Call("CreateAgent", &client::MemoryClient::CreateAgent, create);
  if (!created.ok() && !absl::IsAlreadyExists(created.status())) {
    return absl::Status(created.status().code(),
                        absl::StrCat("creating \"", config_.name, "\" on the memory server at ",
                                     config_.memory_target, ": ", created.status().message()));
  }
  v1::DeclarePredicatesRequest predicates = ConversationPredicates(config_.name);
  v1::Predicate* located = predicates.add_predicates();
  located->set_name(kLocatedAt);
  located->set_functional(true);
  RETURN_IF_ERROR(
      memory_.Call("DeclarePredicates", &client::MemoryClient::DeclarePredicates, predicates)
          .status());
  v1::ImportSeedKnowledgeRequest import;
  import.set_agent_id(config_.name);
  import.set_json(seed_.document);
  *import.mutable_time() = TimestampOf(*now);
  absl::StatusOr<v1::ImportSeedKnowledgeResponse> imported =
      memory_.Call("ImportSeedKnowledge", &client::MemoryClient::ImportSeedKnowledge, import);
  if (!imported.ok()) return imported.status();
  spdlog::info("{}: joined at {} ({} memory, {} places known); seed: {} items added, {} known",
               config_.name, observation_.current_time(), MemoryModeName(config_.recall.mode),
               places_.size(), imported->items(), imported->unchanged_items());
  return absl::OkStatus();
}

v1::Vec3 Agent::Impl::Position() const {
  v1::Vec3 p;
  p.set_x(observation_.pose().position().x());
  p.set_y(observation_.pose().position().y());
  p.set_z(observation_.pose().position().z());
  return p;
}

std::vector<Activity> Agent::Impl::Remaining(absl::Time now) const {
  std::vector<Activity> rest;
  for (const PlannedActivity& p : day_) {
    if (p.activity.end > now) rest.push_back(p.activity);
  }
  return rest;
}

std::optional<PlaceLocation> Agent::Impl::Locate(const std::string& place, absl::Time now) {
  if (place.empty()) return std::nullopt;
  if (auto it = places_.find(place); it != places_.end()) return it->second;
  if (auto it = unknown_places_.find(place);
      it != unknown_places_.end() && now - it->second < kAskAgainAfter) {
    return std::nullopt;
  }
  std::optional<PlaceLocation> found = recall_->LocationOf(place, now);
  if (!found) {
    unknown_places_[place] = now;
    spdlog::info("{}: does not know where {} is", config_.name, place);
    return std::nullopt;
  }
  places_[place] = *found;
  return found;
}

void Agent::Impl::Replan(std::vector<Activity> activities, absl::Time now) {
  std::vector<Activity> day;
  for (const PlannedActivity& p : day_) {
    if (p.activity.end <= now) day.push_back(p.activity);  // what is done stays done
  }
  day.insert(day.end(), activities.begin(), activities.end());
  for (const Activity& a : activities) stats_.scheduled_places.insert(a.place);
  const v1::Vec3 here = Position();
  day_ = PlanDepartures(
      day, here.x(), here.y(), [&](const std::string& p) { return Locate(p, now); },
      [&](double x, double y, const PlaceLocation& to) { return navigator_.WalkSeconds(x, y, to); },
      config_.commute_margin);
}

void Agent::Impl::PlanDay(absl::Time now, StepTiming& timing) {
  planned_day_ = absl::ToCivilDay(now, kTownZone);
  absl::StatusOr<Memories> memories;
  {
    StopWatch watch(&timing.memory);
    memories = recall_->For("Things to consider for my schedule today.", now, Position());
  }
  if (!memories.ok()) {
    spdlog::warn("{}: no memories for the schedule ({}); planning without", config_.name,
                 memories.status().ToString());
    memories = Memories{};
  }
  absl::StatusOr<DaySchedule> schedule;
  {
    StopWatch watch(&timing.decision);
    schedule = backbone_->Schedule({character_, now, kTownZone, *memories});
  }
  ++stats_.schedules;
  if (!schedule.ok()) {
    spdlog::warn("{}: no schedule today: {}", config_.name, schedule.status().ToString());
    return;
  }
  day_.clear();
  {
    StopWatch watch(&timing.memory);
    Replan(schedule->activities, now);
  }
  std::vector<std::string> lines;
  for (const PlannedActivity& p : day_) {
    lines.push_back(absl::StrCat(absl::FormatTime("%H:%M", p.activity.start, kTownZone), " ",
                                 p.activity.description, " (leave ",
                                 absl::FormatTime("%H:%M", p.leave_at, kTownZone), ")"));
  }
  spdlog::info("{}: schedule: {}", config_.name, absl::StrJoin(lines, "; "));
}

void Agent::Impl::CheckGoal(absl::Time now, StepTiming& timing) {
  absl::StatusOr<sim::v1::Character> c = sim_.GetCharacter();
  if (!c.ok() || c->community_goal() == character_.community_goal) return;
  character_.community_goal = c->community_goal();
  spdlog::info("{}: the community goal changed: \"{}\"; planning again", config_.name,
               character_.community_goal);
  RecordAction(absl::StrCat("new community goal: ", character_.community_goal), now);
  PlanDay(now, timing);
}

void Agent::Impl::WriteEvents(std::vector<v1::Event> events) {
  if (events.empty()) return;
  stats_.events_written += events.size();
  v1::AddEventsRequest request;
  request.set_agent_id(config_.name);
  for (v1::Event& e : events) *request.add_events() = std::move(e);
  memory_.Write("AddEvents", [this, request] { return client_.AddEvents(request).status(); });
}

void Agent::Impl::RecordAction(const std::string& description, absl::Time now) {
  WriteEvents(recall_->Stored({writer_->ActionEvent(description, observation_, now)}, now));
}

void Agent::Impl::RecordInteraction(absl::Time now) {
  if (!interaction_) return;
  const Interaction i = *std::move(interaction_);
  interaction_.reset();
  const bool done = observation_.action_status() == sim::v1::SUCCESS;
  std::string description;
  if (i.action == "pick" || i.action == "buy") {
    description = done ? BoughtEvent(i.target, i.place)
                       : NotBoughtEvent(i.target, i.place, observation_.action_explanation());
  } else if (i.action == "put") {
    description = done ? DeliveredEvent(i.target, i.place)
                       : absl::StrCat("could not put down ", i.target, " at ", i.place, ": ",
                                      observation_.action_explanation());
  } else {
    description =
        absl::StrCat(i.action, " ", i.target,
                     done ? "" : " failed: ", done ? "" : observation_.action_explanation());
  }
  spdlog::info("{}: {}", config_.name, description);
  RecordAction(description, now);
  last_reaction_ = absl::InfinitePast();  // decide again with the outcome known
}

void Agent::Impl::Perceive(absl::Time now, FramePerception* view, bool* news, StepTiming& timing) {
  const bool integrate =
      config_.integrate_every <= 1 || stats_.steps % config_.integrate_every == 0;
  if (integrate) {
    absl::StatusOr<FramePerception> seen;
    {
      StopWatch watch(&timing.perception);
      seen = perception_.Perceive(observation_);
    }
    if (seen.ok()) {
      *view = *std::move(seen);
      StopWatch watch(&timing.memory);
      if (!view->delta.blocks.empty()) BatchVoxels(view->place, view->delta);
      if (!view->objects.empty()) {
        v1::ObserveObjectsRequest objects = client::ObserveObjectsRequestOf(
            config_.name, view->place, absl::ToUnixSeconds(now), view->objects);
        memory_.Write("ObserveObjects", [this, objects = std::move(objects)] {
          return client_.ObserveObjects(objects).status();
        });
      }
    } else {
      spdlog::warn("{}: perception failed: {}", config_.name, seen.status().ToString());
      *view = ViewOf(observation_);
    }
  } else {
    *view = ViewOf(observation_);
  }
  // Entrances passed on the way are places learned by seeing them.
  for (const std::string& p : observation_.accessible_places()) {
    if (places_.count(p)) continue;
    places_[p] = {p, observation_.pose().position().x(), observation_.pose().position().y()};
    if (recall_->writes_knowledge()) {
      v1::AddKnowledgeRequest fact;
      fact.set_agent_id(config_.name);
      fact.set_create_missing_nodes(true);
      v1::KnowledgeItem* item = fact.add_items();
      item->set_subject(p);
      item->set_predicate(kLocatedAt);
      item->set_object_literal(LocationValue(places_[p].x, places_[p].y));
      item->set_source(v1::KNOWLEDGE_SOURCE_OBSERVATION);
      *item->mutable_learned_at() = TimestampOf(now);
      memory_.Write("AddKnowledge", [this, fact] { return client_.AddKnowledge(fact).status(); });
    }
  }
  std::vector<v1::Event> events = writer_->EventsOf(observation_, *view, now);
  for (const v1::Event& e : events) {
    // Someone or something new, a line heard, or arriving somewhere: worth a reaction.
    if (e.kind() == "observation" || e.kind() == "conversation" ||
        absl::StartsWith(e.description(), "entered ")) {
      *news = true;
    }
  }
  std::vector<v1::Event> stored;
  {
    StopWatch watch(&timing.decision);  // generative-agents rates importance here
    stored = recall_->Stored(std::move(events), now);
  }
  StopWatch watch(&timing.memory);
  WriteEvents(std::move(stored));
}

void Agent::Impl::BatchVoxels(const std::string& place, const perception::VoxelDelta& delta) {
  if (voxel_batch_.frames > 0 &&
      (voxel_batch_.place != place || voxel_batch_.voxels.voxel_size_m != delta.voxel_size_m)) {
    SendVoxels();
  }
  voxel_batch_.place = place;
  perception::MergeVoxelDelta(voxel_batch_.voxels, delta);
  ++voxel_batch_.frames;
  if (voxel_batch_.frames >= config_.voxel_batch_frames ||
      voxel_batch_.voxels.blocks.size() >= config_.voxel_batch_max_blocks) {
    SendVoxels();
  }
}

void Agent::Impl::SendVoxels() {
  if (voxel_batch_.frames == 0) return;
  v1::IntegrateVoxelsRequest voxels =
      client::IntegrateVoxelsRequestOf(config_.name, voxel_batch_.place, voxel_batch_.voxels);
  voxel_batch_ = VoxelBatch{};
  memory_.Write("IntegrateVoxels", [this, voxels = std::move(voxels)] {
    return client_.IntegrateVoxels(voxels).status();
  });
}

sim::v1::Action Agent::Impl::Navigate(absl::Time now) {
  const PlannedActivity* current = Current(day_, now);
  if (current == nullptr) return Wait();
  std::optional<PlaceLocation> where = Locate(current->activity.place, now);
  if (!where) return Wait();
  if (!navigator_.goal() || navigator_.goal()->name != where->name) {
    spdlog::info("{}: heading to {} for \"{}\" at {}", config_.name, where->name,
                 current->activity.description,
                 absl::FormatTime("%H:%M", current->activity.start, kTownZone));
  }
  navigator_.SetGoal(*where);
  if (navigator_.Arrived(observation_)) return Wait();
  sim::v1::Action action = navigator_.Next(observation_);
  stats_.path_plans = navigator_.plans();
  return action;
}

absl::StatusOr<bool> Agent::Impl::Step() {
  const auto started = std::chrono::steady_clock::now();
  StepTiming timing;
  ASSIGN_OR_RETURN(const absl::Time now, SimTimeOf(observation_));
  RecordInteraction(now);
  FramePerception view;
  bool news = false;
  Perceive(now, &view, &news, timing);
  if (config_.goal_check_every > 0 && stats_.steps % config_.goal_check_every == 0 &&
      stats_.steps > 0) {
    CheckGoal(now, timing);
  }
  if (!planned_day_ || *planned_day_ != absl::ToCivilDay(now, kTownZone)) PlanDay(now, timing);
  std::optional<sim::v1::Action> action = Listen(now, timing);
  if (!action && !conversation_) action = MaybeReact(now, news, view, timing);
  if (!action && conversation_) action = Wait();  // waiting for the partner's reply
  if (!action) {
    StopWatch watch(&timing.memory);  // planning paths is memory's work
    action = Navigate(now);
  }
  timing.total =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  stats_.timings.push_back(timing);
  absl::StatusOr<sim::v1::Observation> next = sim_.Step(*action);
  if (!next.ok()) {
    if (absl::IsFailedPrecondition(next.status()) &&
        absl::StrContains(next.status().message(), "finished")) {
      spdlog::info("{}: the simulation has ended", config_.name);
      return false;
    }
    return next.status();
  }
  observation_ = *std::move(next);
  ++stats_.steps;
  if (observation_.action_status() == sim::v1::FAIL) {
    ++stats_.invalid_actions;
    spdlog::info("{}: the simulator refused the action ({}); carrying on", config_.name,
                 observation_.action_explanation());
  }
  return true;
}

// ---- Agent ----

Agent::Agent(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Agent::~Agent() = default;

absl::StatusOr<std::unique_ptr<Agent>> Agent::Start(const AgentConfig& config,
                                                    std::unique_ptr<Backbone> backbone,
                                                    const std::atomic<bool>* stop) {
  if (config.name.empty()) return absl::InvalidArgumentError("name: required");
  if (backbone == nullptr) return absl::InvalidArgumentError("backbone: required");
  if (config.integrate_every < 1) {
    return absl::InvalidArgumentError("integrate_every: must be >= 1");
  }
  if (config.voxel_batch_frames < 1) {
    return absl::InvalidArgumentError("voxel_batch_frames: must be >= 1");
  }
  if (config.voxel_batch_max_blocks < 1) {
    return absl::InvalidArgumentError("voxel_batch_max_blocks: must be >= 1");
  }
  if (config.react_interval <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("react_interval: must be > 0");
  }
  auto impl = std::make_unique<Impl>(config, std::move(backbone), stop);
  RETURN_IF_ERROR(impl->Start());
  return std::unique_ptr<Agent>(new Agent(std::move(impl)));
}

absl::StatusOr<bool> Agent::Step() { return impl_->Step(); }

absl::Status Agent::Run(int64_t max_steps) {
  for (int64_t n = 0; max_steps < 0 || n < max_steps; ++n) {
    if (impl_->stop_ != nullptr && impl_->stop_->load()) break;
    ASSIGN_OR_RETURN(const bool more, Step());
    if (!more) break;
  }
  return absl::OkStatus();
}

absl::Status Agent::Flush() {
  impl_->SendVoxels();
  return impl_->memory_.Flush();
}

absl::Status Agent::Leave() { return impl_->sim_.Leave(); }

AgentStats Agent::stats() const {
  AgentStats s = impl_->stats_;
  s.memory_calls = impl_->memory_.calls();
  s.pending_writes = impl_->memory_.queued();
  s.backbone = impl_->backbone_->stats();
  return s;
}

std::vector<Activity> Agent::schedule() const {
  std::vector<Activity> out;
  for (const PlannedActivity& p : impl_->day_) out.push_back(p.activity);
  return out;
}

const Character& Agent::character() const { return impl_->character_; }

std::string Agent::place() const { return impl_->observation_.current_place(); }

}  // namespace ella::agent
