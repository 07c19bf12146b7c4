#include "community_run.h"

#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "absl/time/clock.h"
#include "child_process.h"
#include "community_plots.h"
#include "community_report.h"
#include "ella/base/status_macros.h"
#include "ella/client/memory_client.h"
#include "ella/sim/v1/simulator.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "scenario.h"
#include "world_state.h"

namespace ella::community {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

/// Simulated seconds between progress lines.
constexpr int64_t kProgressEvery = 600;

/// The sibling binaries, found next to this one in the build tree or an install.
struct Binaries {
  std::string sim, agent, server;
};

absl::StatusOr<Binaries> FindBinaries(const std::string& bin_dir) {
  fs::path here = bin_dir;
  if (here.empty()) {
    std::error_code error;
    here = fs::read_symlink("/proc/self/exe", error).parent_path();
  }
  const auto first = [&](std::initializer_list<fs::path> candidates) -> std::string {
    for (const fs::path& p : candidates)
      if (::access(p.c_str(), X_OK) == 0) return p.lexically_normal().string();
    return "";
  };
  Binaries b{first({here / "ella-sim", here / "sim" / "ella-sim"}), first({here / "ella-agent"}),
             first({here / "ella-memory-server", here / ".." / "server" / "ella-memory-server"})};
  if (b.sim.empty() || b.agent.empty() || b.server.empty()) {
    return absl::NotFoundError(absl::StrCat(
        "ella-sim, ella-agent and ella-memory-server must be next to ella-community (or give "
        "--bin-dir); looked in ",
        here.string()));
  }
  return b;
}

/// The town's default evaluation, its times scaled to `hours` when given.
absl::StatusOr<sim::Scenario> EvaluationOf(const CommunityConfig& c, const sim::Town& town) {
  sim::Scenario s;
  if (c.evaluation == "influence_battle") {
    s = sim::DefaultInfluenceBattle(town);
  } else if (c.evaluation == "leadership_quest") {
    s = sim::DefaultLeadershipQuest(town);
  } else {
    return absl::InvalidArgumentError(absl::StrCat(
        "--evaluation: \"", c.evaluation, "\" is not one of influence_battle, leadership_quest"));
  }
  if (c.evaluation_hours > 0) {
    const double f = c.evaluation_hours * 3600 / s.duration_s;
    s.duration_s *= f;
    for (sim::Party& p : s.parties) {
      p.start_s *= f;
      p.duration_s *= f;
    }
  }
  RETURN_IF_ERROR(sim::ValidateScenario(s, town));
  return s;
}

std::string FileName(const std::string& name) { return absl::StrReplaceAll(name, {{" ", "_"}}); }

class Run {
 public:
  Run(const CommunityConfig& config, const std::atomic<bool>* stop)
      : config_(config), stop_(stop), out_(config.out_dir) {}

  absl::Status Go() {
    const absl::Time started = absl::Now();
    ASSIGN_OR_RETURN(Binaries bin, FindBinaries(config_.bin_dir));
    std::error_code error;
    fs::create_directories(out_ / "logs", error);
    fs::create_directories(out_ / "agents", error);
    if (error)
      return absl::PermissionDeniedError(absl::StrCat(out_.string(), ": ", error.message()));
    ASSIGN_OR_RETURN(sim::Town town, config_.town_path.empty() ? sim::GenerateTown(config_.generate)
                                                               : sim::LoadTown(config_.town_path));
    RETURN_IF_ERROR(sim::SaveTown(town, (out_ / "town.json").string()));
    const int64_t stage1_steps = static_cast<int64_t>(config_.hours * 3600);
    // Resumed, the world and its step count go on from where stage 1 ended.
    int64_t first_step = 0;
    const bool resumed = !config_.resume_from.empty();
    const fs::path stage1_dir = config_.resume_from;
    if (resumed) {
      ASSIGN_OR_RETURN(const sim::WorldState state,
                       sim::LoadWorldState((stage1_dir / "world.json").string(), town));
      first_step = state.steps;
      const json stage1 = ReadJsonFile((stage1_dir / "report.json").string());
      if (stage1.is_object() && stage1.contains("memory_timeline"))
        timeline_ = stage1["memory_timeline"];
      if (!fs::is_directory(out_ / "memory-data", error)) {
        return absl::FailedPreconditionError(
            absl::StrCat((out_ / "memory-data").string(),
                         ": no checkpoint of stage 1's memory to begin the evaluation from"));
      }
    }
    const int64_t evaluation_step = resumed ? first_step : stage1_steps;
    int64_t total_steps = evaluation_step;
    std::vector<std::string> sim_args = {bin.sim,
                                         "serve",
                                         "--town",
                                         (out_ / "town.json").string(),
                                         "--width",
                                         absl::StrCat(config_.width),
                                         "--height",
                                         absl::StrCat(config_.height),
                                         "--step-deadline-s",
                                         absl::StrCat(config_.step_deadline_s)};
    if (!config_.evaluation.empty()) {
      ASSIGN_OR_RETURN(sim::Scenario scenario, EvaluationOf(config_, town));
      std::ofstream(out_ / "scenario.json") << sim::ScenarioToJson(scenario) << "\n";
      total_steps += static_cast<int64_t>(scenario.duration_s);
      for (const std::string& a :
           {std::string("--scenario"), (out_ / "scenario.json").string(), std::string("--report"),
            (out_ / "evaluation.json").string(), std::string("--evaluation-after-s"),
            absl::StrCat(evaluation_step), std::string("--next-morning")}) {
        sim_args.push_back(a);
      }
    }
    if (resumed) {
      sim_args.push_back("--state");
      sim_args.push_back((stage1_dir / "world.json").string());
    }
    if (!config_.fork_to.empty()) {
      if (!config_.evaluation.empty() || !config_.memory_target.empty()) {
        return absl::InvalidArgumentError(
            "fork_to: only a stage 1 alone, with the memory server started here, can be forked");
      }
      sim_args.push_back("--save-state");
      sim_args.push_back((out_ / "world.json").string());
    }

    // The memory server: the one given, or a fresh one here.
    std::string memory = config_.memory_target;
    if (memory.empty()) {
      ASSIGN_OR_RETURN(const int port, FreeLoopbackPort());
      memory = absl::StrCat("127.0.0.1:", port);
      ASSIGN_OR_RETURN(memory_server_,
                       ChildProcess::Spawn({bin.server, "--listen=" + memory,
                                            "--data_dir=" + (out_ / "memory-data").string()},
                                           (out_ / "logs" / "memory-server.log").string()));
    }
    client::ClientConfig client_config;
    client_config.target = memory;
    client_config.token = config_.token;
    client::MemoryClient client(client_config);
    RETURN_IF_ERROR(client.WaitForReady(std::chrono::seconds(30)));

    ASSIGN_OR_RETURN(const int sim_port, FreeLoopbackPort());
    const std::string sim_target = absl::StrCat("127.0.0.1:", sim_port);
    sim_args.push_back("--listen");
    sim_args.push_back(sim_target);
    ASSIGN_OR_RETURN(simulator_,
                     ChildProcess::Spawn(sim_args, (out_ / "logs" / "sim.log").string()));
    auto channel = grpc::CreateChannel(sim_target, grpc::InsecureChannelCredentials());
    if (!channel->WaitForConnected(absl::ToChronoTime(absl::Now() + absl::Seconds(30)))) {
      return absl::UnavailableError(absl::StrCat("the simulator did not come up on ", sim_target,
                                                 "; see ", (out_ / "logs" / "sim.log").string()));
    }
    auto sim_stub = sim::v1::Simulator::NewStub(channel);

    for (const sim::Character& c : town.characters) {
      std::vector<std::string> args = {bin.agent,
                                       "--name",
                                       c.name,
                                       "--sim",
                                       sim_target,
                                       "--memory",
                                       memory,
                                       "--memory-mode",
                                       config_.memory_mode,
                                       "--width",
                                       absl::StrCat(config_.width),
                                       "--height",
                                       absl::StrCat(config_.height),
                                       "--stats",
                                       (out_ / "agents" / (FileName(c.name) + ".json")).string()};
      if (!config_.token.empty()) {
        args.push_back("--token");
        args.push_back(config_.token);
      }
      if (config_.backbone != "rules") {
        for (const std::string& word :
             {std::string("--backbone"), config_.backbone, std::string("--llm-url"),
              config_.llm_url, std::string("--llm-model"), config_.llm_model,
              std::string("--llm-trace"),
              (out_ / "agents" / (FileName(c.name) + ".llm.jsonl")).string()}) {
          args.push_back(word);
        }
        if (!config_.llm_key_env.empty()) {
          args.push_back("--llm-key-env");
          args.push_back(config_.llm_key_env);
        }
      }
      if (config_.evaluation.empty()) {
        args.push_back("--steps");
        args.push_back(absl::StrCat(stage1_steps));
      }
      ASSIGN_OR_RETURN(
          ChildProcess agent,
          ChildProcess::Spawn(args,
                              (out_ / "logs" / ("agent-" + FileName(c.name) + ".log")).string()));
      agents_.push_back(std::move(agent));
    }
    std::fprintf(
        stderr, "[ella-community] %zu agents on %s (%s memory, %s backbone), stage 1 %.2f h%s%s\n",
        agents_.size(), town.name.c_str(), config_.memory_mode.c_str(), config_.backbone.c_str(),
        config_.hours, config_.evaluation.empty() ? "" : ", then ", config_.evaluation.c_str());

    // Progress until every agent has ended (the evaluation finished, or stage 1 did).
    int64_t steps = first_step, next_line = (first_step / kProgressEvery + 1) * kProgressEvery;
    std::string clock;
    uint64_t conversations = 0;
    bool stopped = false;
    const auto observe = [&] {
      grpc::ClientContext context;
      context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(5)));
      sim::v1::WorldState state;
      if (sim_stub->Observe(&context, sim::v1::ObserveRequest(), &state).ok()) {
        steps = state.steps();
        clock = state.current_time();
        conversations = state.conversations();
      }
    };
    while (true) {
      if (stop_ != nullptr && stop_->load()) {
        stopped = true;
        break;
      }
      size_t running = 0;
      for (ChildProcess& a : agents_) running += !a.Exited();
      if (running == 0) break;
      observe();
      if (steps >= next_line) {
        timeline_.push_back(Sample(client, steps, clock));
        const double elapsed = absl::ToDoubleSeconds(absl::Now() - started);
        const double rate = (steps - first_step) / std::max(elapsed, 1e-3);
        std::fprintf(
            stderr,
            "[ella-community] %s  step %lld/%lld (%s)  %.1f steps/s  ETA %.0f s  "
            "%llu conversations\n",
            clock.c_str(), static_cast<long long>(steps), static_cast<long long>(total_steps),
            config_.evaluation.empty() || steps < evaluation_step ? "stage 1" : "evaluation", rate,
            (total_steps - steps) / std::max(rate, 1e-3),
            static_cast<unsigned long long>(conversations));
        next_line = (steps / kProgressEvery + 1) * kProgressEvery;
      }
      absl::SleepFor(absl::Milliseconds(500));
    }

    // Ending: agents first (they finish their step and leave), then the simulator (it writes
    // the evaluation's report, marked partial if it did not finish), then the memory server.
    for (ChildProcess& a : agents_) ::kill(a.pid(), SIGTERM);
    for (ChildProcess& a : agents_) a.Stop(absl::Seconds(30));
    observe();  // the steps the world ran, not those of the last progress poll
    timeline_.push_back(Sample(client, steps, clock));
    json agents = json::object();
    const json& last = timeline_.back()["agents"];
    for (const sim::Character& c : town.characters) {
      const fs::path stats = fs::path("agents") / (FileName(c.name) + ".json");
      json entry = {{"stats", ReadJsonFile(out_ / stats)}};
      if (resumed) entry["stage1_stats"] = ReadJsonFile(stage1_dir / stats);
      const json stored = last.contains(c.name) ? last[c.name] : json::object();
      for (const char* key : {"events", "episodic_bytes", "semantic_bytes", "spatial_bytes"})
        entry[key] = stored.value(key, 0);
      agents[c.name] = entry;
    }
    WriteMaps(client, town, agents);
    simulator_.Stop(absl::Seconds(20));  // it writes world.json when forked
    // The agents have flushed their writes and left: each fork's memory begins here.
    absl::Status forked = absl::OkStatus();
    for (const std::string& dir : stopped ? std::vector<std::string>() : config_.fork_to) {
      fs::create_directories(dir, error);
      absl::StatusOr<memory::v1::CheckpointResponse> checkpoint =
          client.Checkpoint((fs::path(dir) / "memory-data").string());
      if (!checkpoint.ok()) {
        forked = absl::Status(checkpoint.status().code(),
                              absl::StrCat("checkpoint of stage 1's memory for ", dir, ": ",
                                           checkpoint.status().message()));
        break;
      }
    }
    if (memory_server_.pid() > 0) memory_server_.Stop(absl::Seconds(60));
    RunFacts facts{
        town.name,
        config_.memory_mode,
        config_.evaluation,
        config_.hours,
        steps,
        absl::ToDoubleSeconds(absl::Now() - started),
        stopped,
        config_.backbone == "rules"
            ? config_.backbone
            : absl::StrCat(config_.backbone, " ", config_.llm_model, " at ", config_.llm_url)};
    json evaluation =
        config_.evaluation.empty() ? json(nullptr) : ReadJsonFile(out_ / "evaluation.json");
    if (evaluation.is_object()) facts.partial |= evaluation.value("partial", false);
    json report = ReportOf(facts, evaluation, agents);
    report["memory_timeline"] = timeline_;
    if (resumed) {
      report["stage1_from"] = stage1_dir.string();
      report["first_step"] = first_step;
    }
    std::ofstream(out_ / "report.json") << report.dump(1) << "\n";
    std::ofstream(out_ / "summary.md") << SummaryOf(report);
    for (const auto& [file, charts] : {std::pair{"news.png", NewsCharts(report)},
                                       std::pair{"memory.png", MemoryCharts(report)}}) {
      if (absl::Status s = WriteCharts(charts, (out_ / file).string()); !s.ok())
        std::fprintf(stderr, "[ella-community] %s\n", s.ToString().c_str());
    }
    std::fprintf(stderr, "[ella-community] %s: wrote %s (report.json, summary.md, plots, maps/)\n",
                 stopped ? "stopped" : "finished", out_.c_str());
    return forked;
  }

  /// Every agent's stored bytes now, as one memory_timeline entry.
  json Sample(client::MemoryClient& client, int64_t steps, const std::string& clock) const {
    json agents = json::object();
    absl::StatusOr<std::vector<memory::v1::Agent>> listed = client.ListAgents();
    if (listed.ok()) {
      for (const memory::v1::Agent& a : *listed) {
        agents[a.agent_id()] = {{"events", a.event_count()},
                                {"episodic_bytes", a.episodic_bytes()},
                                {"semantic_bytes", a.semantic_bytes()},
                                {"spatial_bytes", a.spatial_bytes()}};
      }
    }
    return {{"step", steps}, {"time", clock}, {"agents", agents}};
  }

  /// Each agent's explored map of the town with the buildings of its schedules drawn on it,
  /// rendered by the memory server (the paper's coverage figure).
  void WriteMaps(client::MemoryClient& client, const sim::Town& town, const json& agents) const {
    std::error_code error;
    fs::create_directories(out_ / "maps", error);
    for (const sim::Character& c : town.characters) {
      memory::v1::GetOccupancyMapRequest request;
      request.set_agent_id(c.name);
      request.set_render_png(true);
      request.set_max_side(600);
      memory::v1::Rect* bounds = request.mutable_bounds();
      bounds->set_max_x(town.size_m);
      bounds->set_max_y(town.size_m);
      const json stats = agents.contains(c.name) ? agents[c.name].value("stats", json()) : json();
      const json places =
          stats.is_object() ? stats.value("scheduled_places", json::array()) : json::array();
      for (const json& place : places) {
        const int p = town.FindPlace(place.get<std::string>());
        if (p < 0 || town.places[p].building < 0) continue;
        const sim::Building& b = town.buildings[town.places[p].building];
        memory::v1::Building* drawn = request.add_buildings();
        drawn->set_name(b.name);
        drawn->mutable_footprint()->set_min_x(b.footprint.min.x);
        drawn->mutable_footprint()->set_min_y(b.footprint.min.y);
        drawn->mutable_footprint()->set_max_x(b.footprint.max.x);
        drawn->mutable_footprint()->set_max_y(b.footprint.max.y);
      }
      absl::StatusOr<memory::v1::GetOccupancyMapResponse> map = client.GetOccupancyMap(request);
      if (!map.ok()) {
        std::fprintf(stderr, "[ella-community] no map of %s: %s\n", c.name.c_str(),
                     map.status().ToString().c_str());
        continue;
      }
      std::ofstream(out_ / "maps" / (FileName(c.name) + ".png"), std::ios::binary) << map->png();
    }
  }

  ~Run() {
    // Whatever happened, nothing is left running.
    for (ChildProcess& a : agents_) a.Stop(absl::Seconds(5));
    if (simulator_.pid() > 0) simulator_.Stop(absl::Seconds(5));
    if (memory_server_.pid() > 0) memory_server_.Stop(absl::Seconds(30));
  }

 private:
  const CommunityConfig& config_;
  const std::atomic<bool>* stop_;
  fs::path out_;
  ChildProcess memory_server_, simulator_;
  std::vector<ChildProcess> agents_;
  json timeline_ = json::array();  ///< memory bytes per agent, a sample per progress line
};

}  // namespace

absl::Status RunCommunity(const CommunityConfig& config, const std::atomic<bool>* stop) {
  if (config.out_dir.empty()) return absl::InvalidArgumentError("--out: required");
  if (!(config.hours >= 0)) return absl::InvalidArgumentError("--hours: must be >= 0");
  Run run(config, stop);
  return run.Go();
}

absl::StatusOr<std::vector<PartCost>> RunEvaluations(const CommunityConfig& config,
                                                     const std::vector<std::string>& evaluations,
                                                     const std::atomic<bool>* stop) {
  if (config.out_dir.empty()) return absl::InvalidArgumentError("--out: required");
  std::vector<PartCost> costs;
  const auto stopped = [&] { return stop != nullptr && stop->load(); };
  const auto timed = [&](const std::string& part, const CommunityConfig& c) -> absl::Status {
    const absl::Time started = absl::Now();
    const double cpu_before = ChildrenCpuSeconds();
    RETURN_IF_ERROR(RunCommunity(c, stop));
    costs.push_back(
        {part, absl::ToDoubleSeconds(absl::Now() - started), ChildrenCpuSeconds() - cpu_before});
    return absl::OkStatus();
  };
  const fs::path out = config.out_dir;
  if (evaluations.size() == 1 || !config.memory_target.empty()) {
    for (const std::string& evaluation : evaluations) {
      if (stopped()) break;
      CommunityConfig c = config;
      c.evaluation = evaluation;
      if (evaluations.size() > 1) c.out_dir = (out / evaluation).string();
      RETURN_IF_ERROR(timed(evaluation, c));
    }
    return costs;
  }
  CommunityConfig stage1 = config;
  stage1.evaluation.clear();
  stage1.out_dir = (out / "stage1").string();
  // Hours of stage 1 are not spent before finding that their results could not be kept.
  std::vector<fs::path> made = {out / "stage1" / "memory-data"};
  for (const std::string& evaluation : evaluations) made.push_back(out / evaluation);
  std::error_code error;
  for (const fs::path& dir : made) {
    if (fs::exists(dir, error)) {
      return absl::AlreadyExistsError(absl::StrCat(
          dir.string(), " is left from an earlier run: give a new --out, or remove it"));
    }
  }
  for (const std::string& evaluation : evaluations)
    stage1.fork_to.push_back((out / evaluation).string());
  RETURN_IF_ERROR(timed("stage1", stage1));
  for (const std::string& evaluation : evaluations) {
    if (stopped()) break;
    CommunityConfig c = config;
    c.evaluation = evaluation;
    c.out_dir = (out / evaluation).string();
    c.town_path = (out / "stage1" / "town.json").string();
    c.resume_from = stage1.out_dir;
    RETURN_IF_ERROR(timed(evaluation, c));
  }
  return costs;
}

}  // namespace ella::community
