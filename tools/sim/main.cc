// ella-sim: the built-in community simulator. See `ella-sim help` and the README's "Simulator".
#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "args.h"
#include "ella/base/lock_order_checks.h"
#include "ella/base/malloc_tuning.h"
#include "ella/base/status_macros.h"
#include "nearest_word.h"
#include "runner.h"
#include "sim_service.h"
#include "town_generator.h"
#include "town_map.h"

namespace ella::sim {
namespace {

constexpr const char* kIntro =
    "ella-sim: a fast, deterministic community simulator (ViCo protocol)\n\n";
constexpr const char* kTownNote =
    "\nTOWN is --town FILE, or --preset NAME [--seed S --agents N --groups G --size M] to "
    "generate one.\n'ella-sim COMMAND --help' shows one command.\n";

/// Each command with its usage lines.
const std::vector<std::pair<std::string, std::string>>& CommandUsages() {
  static const auto* usages = new std::vector<std::pair<std::string, std::string>>{
      {"generate",
       "  ella-sim generate [--preset dense_grid|old_town|sprawl] [--seed S] [--agents 15]\n"
       "                    [--groups 4] [--size 600] [--start-time 2024-06-03T08:00:00]\n"
       "                    --out TOWN.json\n"},
      {"serve",
       "  ella-sim serve    TOWN [--listen 127.0.0.1:50061] [--step-deadline-s 10]\n"
       "                    [--width 128 --height 128 --fov 90]\n"
       "                    [--evaluation influence_battle|leadership_quest | --scenario FILE]\n"
       "                    [--report REPORT.json] [--evaluation-after-s S [--next-morning]]\n"
       "      The evaluation begins after S simulated seconds (0: at once), the agents keeping\n"
       "      their state; --next-morning first skips the clock to the next day at the town's\n"
       "      start time.\n"
       "                    [--state WORLD.json] [--save-state WORLD.json]\n"
       "      Ctrl-C or SIGTERM before the evaluation ends writes the report so far, marked\n"
       "      \"partial\": true. --save-state writes the world (poses, hands, cash, stock,\n"
       "      items, clock, utterances) when the server stops; --state begins from such a file\n"
       "      (the step count and clock go on from it), e.g. each evaluation after one shared\n"
       "      first stage.\n"},
      {"run",
       "  ella-sim run      TOWN [--steps 3600] [--no-render] [--width 128 --height 128]\n"
       "                    [--threads 2] [--trajectories T.csv --trajectory-every 10]\n"
       "                    [--frames DIR --frame-every 600]\n"
       "                    [--evaluation KIND | --scenario FILE] [--report REPORT.json]\n"
       "      --trajectory-every N: one CSV row per agent every N steps (step,agent,x,y,place).\n"
       "      Frames: DIR/NAME_STEP.png (RGB), .depth.pfm (z-depth, m) and .json (pose), spaces\n"
       "      in NAME as _; `ellactl integrate` reads them. Ctrl-C stops at the end of the\n"
       "      step: complete CSV lines, and the report so far marked \"partial\": true.\n"},
      {"scenario",
       "  ella-sim scenario TOWN --kind influence_battle|leadership_quest --out SCENARIO.json\n"},
      {"map",
       "  ella-sim map      TOWN [--trajectories T.csv] [--metres-per-pixel 0.5] --out MAP.png\n"},
      {"bench", "  ella-sim bench    TOWN [--steps 60] [--grpc-steps 60] [--sizes 128,512]\n"},
  };
  return *usages;
}

std::string FullUsage() {
  std::string usage = kIntro;
  for (const auto& [name, lines] : CommandUsages()) absl::StrAppend(&usage, lines);
  return absl::StrCat(usage, kTownNote);
}

/// The usage of one command, or nothing for an unknown one.
std::optional<std::string> CommandUsage(const std::string& command) {
  for (const auto& [name, lines] : CommandUsages()) {
    if (name == command) return absl::StrCat("Usage:\n", lines, kTownNote);
  }
  return std::nullopt;
}

/// The options each command takes (cli::Args checks them and suggests the nearest for a typo).
const std::map<std::string, cli::OptionSpec>& CommandOptions() {
  static const auto* options = [] {
    const std::set<std::string> town = {"town",   "preset", "seed",      "agents",
                                        "groups", "size",   "start-time"};
    const std::set<std::string> camera = {"width", "height", "fov"};
    const std::set<std::string> evaluation = {"evaluation", "scenario", "report"};
    const auto with = [&](std::initializer_list<std::set<std::string>> sets,
                          std::set<std::string> own, std::set<std::string> switches = {}) {
      for (const std::set<std::string>& set : sets) own.insert(set.begin(), set.end());
      switches.insert("help");
      return cli::OptionSpec{std::move(own), std::move(switches)};
    };
    return new std::map<std::string, cli::OptionSpec>{
        {"generate", with({town}, {"out"})},
        {"serve", with({town, camera, evaluation},
                       {"listen", "step-deadline-s", "evaluation-after-s", "state", "save-state"},
                       {"next-morning"})},
        {"run",
         with({town, camera, evaluation},
              {"steps", "threads", "trajectories", "trajectory-every", "frames", "frame-every"},
              {"no-render"})},
        {"scenario", with({town}, {"kind", "out"})},
        {"map", with({town}, {"trajectories", "metres-per-pixel", "out"})},
        {"bench", with({town}, {"steps", "grpc-steps", "sizes"})},
    };
  }();
  return *options;
}

/// The command's options; every word after the command must be one of them.
absl::StatusOr<cli::Args> Parse(const std::string& command, const std::vector<std::string>& words) {
  ASSIGN_OR_RETURN(cli::Args parsed, cli::Args::Parse(words, CommandOptions().at(command)));
  if (!parsed.positional().empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("unexpected argument ", parsed.positional()[0], " for ", command));
  }
  return parsed;
}

absl::StatusOr<Town> TownOf(const cli::Args& args) {
  if (args.Has("town")) return LoadTown(args.GetOr("town", ""));
  GeneratorConfig g;
  const auto preset = ParseTownPreset(args.GetOr("preset", "dense_grid"));
  if (!preset) return absl::InvalidArgumentError("--preset: dense_grid, old_town or sprawl");
  g.preset = *preset;
  absl::StatusOr<double> seed = args.GetNumber("seed", 1), agents = args.GetNumber("agents", 15),
                         groups = args.GetNumber("groups", 4), size = args.GetNumber("size", 600);
  for (const auto* v : {&seed, &agents, &groups, &size})
    if (!v->ok()) return v->status();
  g.seed = static_cast<uint64_t>(*seed);
  g.agents = static_cast<int>(*agents);
  g.groups = static_cast<int>(*groups);
  g.size_m = *size;
  g.start_time = args.GetOr("start-time", g.start_time);
  return GenerateTown(g);
}

/// The scenario of --scenario FILE, or the default one of the evaluation named by `kind_option`
/// (--evaluation; --kind for the scenario command); none when neither is given.
absl::StatusOr<std::optional<Scenario>> ScenarioOf(const cli::Args& args, const Town& town,
                                                   const std::string& kind_option = "evaluation") {
  if (args.Has("scenario")) {
    ASSIGN_OR_RETURN(Scenario s, LoadScenario(args.GetOr("scenario", ""), town));
    return std::optional<Scenario>(s);
  }
  if (!args.Has(kind_option)) return std::optional<Scenario>();
  const std::string kind = args.GetOr(kind_option, "");
  Scenario s;
  if (kind == "influence_battle")
    s = DefaultInfluenceBattle(town);
  else if (kind == "leadership_quest")
    s = DefaultLeadershipQuest(town);
  else
    return absl::InvalidArgumentError(
        absl::StrCat("--", kind_option, ": influence_battle or leadership_quest"));
  RETURN_IF_ERROR(ValidateScenario(s, town));
  return std::optional<Scenario>(s);
}

absl::Status CameraOf(const cli::Args& args, CameraConfig& camera) {
  absl::StatusOr<double> w = args.GetNumber("width", camera.width),
                         h = args.GetNumber("height", camera.height),
                         fov = args.GetNumber("fov", camera.fov_deg);
  for (const auto* v : {&w, &h, &fov})
    if (!v->ok()) return v->status();
  camera.width = static_cast<int>(*w);
  camera.height = static_cast<int>(*h);
  camera.fov_deg = *fov;
  return ValidateCamera(camera);
}

absl::Status Generate(const cli::Args& args) {
  ASSIGN_OR_RETURN(Town town, TownOf(args));
  const std::string out = args.GetOr("out", "");
  if (out.empty()) return absl::InvalidArgumentError("--out: where to write the town");
  RETURN_IF_ERROR(SaveTown(town, out));
  std::printf("wrote %s: %zu streets, %zu buildings, %zu places, %zu groups, %zu characters\n",
              out.c_str(), town.streets.size(), town.buildings.size(), town.places.size(),
              town.groups.size(), town.characters.size());
  return absl::OkStatus();
}

std::atomic<bool> g_stop{false};

absl::Status Serve(const cli::Args& args) {
  ASSIGN_OR_RETURN(Town town, TownOf(args));
  Simulation::Config config;
  RETURN_IF_ERROR(CameraOf(args, config.camera));
  ASSIGN_OR_RETURN(std::optional<Scenario> scenario, ScenarioOf(args, town));
  config.scenario = scenario;
  config.report_path = args.GetOr("report", config.scenario ? "report.json" : "");
  ASSIGN_OR_RETURN(double after, args.GetNumber("evaluation-after-s", 0));
  if (after < 0) return absl::InvalidArgumentError("--evaluation-after-s: must be >= 0");
  if ((after > 0 || args.Has("next-morning")) && !scenario) {
    return absl::InvalidArgumentError(
        "--evaluation-after-s and --next-morning need --evaluation KIND or --scenario FILE");
  }
  config.scenario_start_step = static_cast<int64_t>(std::llround(after / config.world.step_s));
  config.scenario_next_morning = args.Has("next-morning");
  ASSIGN_OR_RETURN(double deadline, args.GetNumber("step-deadline-s", 10));
  if (deadline < 0) return absl::InvalidArgumentError("--step-deadline-s: must be >= 0");
  config.lockstep.step_deadline = absl::Seconds(deadline);
  if (args.Has("state")) {
    ASSIGN_OR_RETURN(WorldState state, LoadWorldState(args.GetOr("state", ""), town));
    config.initial_state = std::move(state);
  }
  const std::string save_state = args.GetOr("save-state", "");
  const std::string listen = args.GetOr("listen", "127.0.0.1:50061");
  Simulation simulation(town, config);
  RETURN_IF_ERROR(simulation.status());
  ASSIGN_OR_RETURN(std::unique_ptr<SimServer> server, SimServer::Start(&simulation, listen));
  std::printf("ella-sim serving %s (%zu characters) on port %d\n", town.name.c_str(),
              town.characters.size(), server->port());
  std::fflush(stdout);
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  std::thread watcher([&] {
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    server->Shutdown();
  });
  server->Wait();
  g_stop = true;
  watcher.join();
  if (!save_state.empty()) {
    RETURN_IF_ERROR(simulation.SaveState(save_state));
    std::printf("wrote the world at step %lld to %s\n",
                static_cast<long long>(simulation.Read([](const World& w) { return w.steps(); })),
                save_state.c_str());
  }
  ASSIGN_OR_RETURN(bool partial, simulation.WritePartialReport());
  if (partial) {
    std::printf("stopped before the evaluation ended: wrote the report so far to %s (partial)\n",
                config.report_path.c_str());
  }
  return absl::OkStatus();
}

absl::Status Run(const cli::Args& args) {
  ASSIGN_OR_RETURN(Town town, TownOf(args));
  RunConfig config;
  RETURN_IF_ERROR(CameraOf(args, config.camera));
  absl::StatusOr<double> steps = args.GetNumber("steps", 3600),
                         threads = args.GetNumber("threads", 2),
                         every = args.GetNumber("frame-every", 600),
                         traj_every = args.GetNumber("trajectory-every", 10);
  for (const auto* v : {&steps, &threads, &every, &traj_every})
    if (!v->ok()) return v->status();
  if (*steps < 1 || *threads < 1 || *every < 1 || *traj_every < 1)
    return absl::InvalidArgumentError(
        "--steps, --threads, --frame-every, --trajectory-every: must be >= 1");
  config.steps = static_cast<int64_t>(*steps);
  config.threads = static_cast<int>(*threads);
  config.frame_every = static_cast<int64_t>(*every);
  config.trajectory_every = static_cast<int64_t>(*traj_every);
  config.render = !args.Has("no-render");
  config.trajectories_csv = args.GetOr("trajectories", "");
  config.frames_dir = args.GetOr("frames", "");
  ASSIGN_OR_RETURN(std::optional<Scenario> scenario, ScenarioOf(args, town));
  config.scenario = scenario;
  config.report_path = args.GetOr("report", "");
  config.stop = &g_stop;
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  ASSIGN_OR_RETURN(RunResult result, RunInProcess(town, config));
  if (result.stopped) std::printf("interrupted: ");
  std::printf("%lld steps of %zu agents in %.2f s: %.1f steps/s\n",
              static_cast<long long>(result.steps), town.characters.size(), result.seconds,
              result.steps_per_second);
  if (!result.report_json.empty() && config.report_path.empty())
    std::printf("%s\n", result.report_json.c_str());
  return absl::OkStatus();
}

absl::Status WriteScenario(const cli::Args& args) {
  ASSIGN_OR_RETURN(Town town, TownOf(args));
  ASSIGN_OR_RETURN(std::optional<Scenario> scenario, ScenarioOf(args, town, "kind"));
  if (!scenario) return absl::InvalidArgumentError("--kind: influence_battle or leadership_quest");
  const std::string out = args.GetOr("out", "");
  if (out.empty()) return absl::InvalidArgumentError("--out: where to write the scenario");
  std::ofstream file(out);
  file << ScenarioToJson(*scenario) << "\n";
  if (!file) return absl::UnavailableError("cannot write " + out);
  std::printf("wrote %s\n", out.c_str());
  return absl::OkStatus();
}

absl::Status Map(const cli::Args& args) {
  ASSIGN_OR_RETURN(Town town, TownOf(args));
  std::vector<Trajectory> trajectories;
  if (args.Has("trajectories")) {
    ASSIGN_OR_RETURN(std::vector<Trajectory> t, LoadTrajectories(args.GetOr("trajectories", "")));
    trajectories = t;
  }
  MapConfig config;
  ASSIGN_OR_RETURN(double mpp, args.GetNumber("metres-per-pixel", config.metres_per_pixel));
  config.metres_per_pixel = mpp;
  const std::string out = args.GetOr("out", "");
  if (out.empty()) return absl::InvalidArgumentError("--out: where to write the PNG");
  RETURN_IF_ERROR(WriteTownMap(town, trajectories, config, out));
  std::printf("wrote %s\n", out.c_str());
  return absl::OkStatus();
}

absl::Status Bench(const cli::Args& args) {
  ASSIGN_OR_RETURN(Town town, TownOf(args));
  ASSIGN_OR_RETURN(double steps, args.GetNumber("steps", 60));
  ASSIGN_OR_RETURN(double grpc_steps, args.GetNumber("grpc-steps", 60));
  std::vector<int> sizes;
  for (absl::string_view s : absl::StrSplit(args.GetOr("sizes", "128,512"), ',')) {
    int v;
    if (!absl::SimpleAtoi(s, &v) || v < 1 || v > 1024)
      return absl::InvalidArgumentError("--sizes: e.g. 128,512");
    sizes.push_back(v);
  }
  std::printf("town %s: %zu agents, %zu buildings; %u hardware threads\n", town.name.c_str(),
              town.characters.size(), town.buildings.size(), std::thread::hardware_concurrency());
  RunConfig base;
  base.render = false;
  base.steps = static_cast<int64_t>(steps) * 20;  // stepping alone is fast: more steps
  ASSIGN_OR_RETURN(RunResult world_only, RunInProcess(town, base));
  std::printf("%-34s %10.1f steps/s\n", "world only (no rendering)", world_only.steps_per_second);
  for (int size : sizes) {
    RunConfig config = base;
    config.steps = static_cast<int64_t>(steps);
    config.render = true;
    config.camera.width = config.camera.height = size;
    ASSIGN_OR_RETURN(RunResult alone, RunInProcess(town, config));
    config.steps = static_cast<int64_t>(grpc_steps);
    ASSIGN_OR_RETURN(RunResult remote, RunOverGrpc(town, config));
    const double day_s = 34200 / alone.steps_per_second,
                 day_grpc_s = 34200 / remote.steps_per_second;
    std::printf("%dx%d rgb+depth+seg, in process    %10.1f steps/s  (9 h day: %.0f s)\n", size,
                size, alone.steps_per_second, day_s);
    std::printf(
        "%dx%d rgb+depth+seg, gRPC clients  %10.1f steps/s  (9 h day: %.0f s; %.2fx in-process)\n",
        size, size, remote.steps_per_second, day_grpc_s,
        remote.steps_per_second / alone.steps_per_second);
  }
  return absl::OkStatus();
}

int Main(int argc, char** argv) {
  // Every step allocates and frees megabytes of frames and messages on many threads; glibc's
  // defaults hand them back to the kernel each time and fault them in again (a third of the
  // gRPC run's time). Keep them.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  if (argc < 2) {
    std::fputs(FullUsage().c_str(), stderr);
    return 2;
  }
  const std::string command = argv[1];
  const std::vector<std::string> words(argv + 2, argv + argc);
  const bool help =
      cli::IsHelpWord(command) || std::any_of(words.begin(), words.end(), cli::IsHelpWord);
  const std::optional<std::string> usage = CommandUsage(command);
  if (command == "help" || (help && !usage)) {
    std::fputs(FullUsage().c_str(), stdout);
    return 0;
  }
  if (!usage) {
    std::vector<std::string> names;
    for (const auto& [name, lines] : CommandUsages()) names.push_back(name);
    std::string message = absl::StrCat("unknown command \"", command, "\"");
    if (std::optional<std::string> near = cli::NearestWord(command, names)) {
      absl::StrAppend(&message, "; did you mean \"", *near, "\"?");
    }
    std::fprintf(stderr, "ella-sim: %s\n'ella-sim help' lists the commands.\n", message.c_str());
    return 2;
  }
  if (help) {  // before parsing: the rest of the line need not be valid
    std::fputs(usage->c_str(), stdout);
    return 0;
  }
  absl::StatusOr<cli::Args> args = Parse(command, words);
  if (!args.ok()) {
    std::fprintf(stderr, "ella-sim %s: %s\n'ella-sim %s --help' shows its options.\n",
                 command.c_str(), std::string(args.status().message()).c_str(), command.c_str());
    return 2;
  }
  absl::Status status;
  const std::string& c = command;
  if (c == "generate")
    status = Generate(*args);
  else if (c == "serve")
    status = Serve(*args);
  else if (c == "run")
    status = Run(*args);
  else if (c == "scenario")
    status = WriteScenario(*args);
  else if (c == "map")
    status = Map(*args);
  else
    status = Bench(*args);
  if (!status.ok()) {
    std::fprintf(stderr, "ella-sim %s: %s\n", c.c_str(), std::string(status.message()).c_str());
    return status.code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
  }
  return 0;
}

}  // namespace
}  // namespace ella::sim

int main(int argc, char** argv) {
  ella::DisableLockOrderChecks();
  ella::KeepFreedMemoryForReuse();
  return ella::sim::Main(argc, argv);
}
