// ella-agent: one Ella agent (one character) against ella-sim serve and ella-memory-server.
// See `ella-agent --help` and agent/README.md.
#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <fstream>
#include <iostream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "args.h"
#include "ella/agent/agent.h"
#include "ella/agent/openai_backbone.h"
#include "ella/agent/rules_backbone.h"
#include "ella/base/lock_order_checks.h"
#include "ella/base/malloc_tuning.h"
#include "ella/sim/v1/simulator.grpc.pb.h"
#include "nlohmann/json.hpp"

namespace ella::agent {
namespace {

constexpr const char* kUsage =
    "ella-agent: one Ella agent, a client of ella-sim serve and ella-memory-server\n\n"
    "  ella-agent --name NAME | --character I [--sim 127.0.0.1:50061] [--memory 127.0.0.1:50051]\n"
    "             [--token T | --token-file FILE]\n"
    "             [--backbone rules|openai] [--llm-url URL --llm-model M]\n"
    "             [--llm-key-env OPENAI_API_KEY] [--llm-trace FILE.jsonl]\n"
    "             [--memory-mode ella|generative-agents|coela] [--coela-window 20]\n"
    "             [--react-interval-s 300] [--integrate-every 1] [--voxel-batch-frames 10]\n"
    "             [--width 128 --height 128]\n"
    "             [--steps N] [--stats FILE.json] [--log-level info|warn|debug]\n\n"
    "Every frame's voxels are integrated; --voxel-batch-frames sums that many frames into one\n"
    "IntegrateVoxels call (sent early before each path plan and on entering a place).\n"
    "Runs the character until the simulation ends, --steps have run, or SIGTERM/Ctrl-C (the\n"
    "step in progress finishes, the agent leaves, exit 0). One log line per decision.\n"
    "--stats writes the step times (p50/p99), memory calls by RPC and the backbone's counts.\n"
    "--character I plays the town's character number I (from 0), named by the simulator\n"
    "(waited for up to 60 s): one command line for every agent of a compose file.\n"
    "--token-file reads the bearer token from FILE (a server's admin-token file).\n";

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

std::string StatsJson(const Agent& agent, const AgentConfig& config) {
  const AgentStats s = agent.stats();
  std::string out = absl::StrFormat(
      "{\"name\": \"%s\", \"memory_mode\": \"%s\", \"steps\": %d, \"events_written\": %d, "
      "\"conversations\": %d, \"reactions\": %d, \"schedules\": %d, \"path_plans\": %d, "
      "\"invalid_actions\": %d, \"backbone_calls\": %d, \"backbone_retries\": %d, "
      "\"backbone_fallbacks\": %d",
      config.name, MemoryModeName(config.recall.mode), s.steps, s.events_written, s.conversations,
      s.reactions, s.schedules, s.path_plans, s.invalid_actions, s.backbone.calls,
      s.backbone.retries, s.backbone.fallbacks);
  out += ", \"memory_calls\": {";
  bool first = true;
  uint64_t total = 0;
  for (const auto& [rpc, n] : s.memory_calls) {
    absl::StrAppend(&out, first ? "" : ", ", "\"", rpc, "\": ", n);
    first = false;
    total += n;
  }
  absl::StrAppend(&out, "}, \"memory_calls_total\": ", total, ", \"scheduled_places\": [");
  first = true;
  for (const std::string& place : s.scheduled_places) {
    absl::StrAppend(&out, first ? "" : ", ", nlohmann::json(place).dump());
    first = false;
  }
  out += "]";
  const auto series = [&](double StepTiming::*field) {
    std::vector<double> v;
    for (const StepTiming& t : s.timings) v.push_back(t.*field);
    return v;
  };
  for (const auto& [name, field] : std::vector<std::pair<const char*, double StepTiming::*>>{
           {"perception", &StepTiming::perception},
           {"memory", &StepTiming::memory},
           {"decision", &StepTiming::decision},
           {"total", &StepTiming::total}}) {
    const std::vector<double> v = series(field);
    absl::StrAppend(&out, absl::StrFormat(", \"%s_ms\": {\"p50\": %.3f, \"p99\": %.3f}", name,
                                          Percentile(v, 0.5), Percentile(v, 0.99)));
  }
  return out + "}\n";
}

/// The name of the town's character number `index`, asked of the simulator. Waits up to
/// `wait` for the simulator to come up, as in a compose file where every service starts at once.
absl::StatusOr<std::string> CharacterName(const std::string& sim_target, size_t index,
                                          absl::Duration wait) {
  auto stub = sim::v1::Simulator::NewStub(
      grpc::CreateChannel(sim_target, grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_wait_for_ready(true);
  context.set_deadline(absl::ToChronoTime(absl::Now() + wait));
  sim::v1::GetTownResponse town;
  if (grpc::Status s = stub->GetTown(&context, sim::v1::GetTownRequest(), &town); !s.ok()) {
    return absl::UnavailableError(absl::StrCat("--character: asking the simulator at ", sim_target,
                                               " for its town: ", s.error_message()));
  }
  const nlohmann::json parsed = nlohmann::json::parse(town.town_json(), nullptr, false);
  if (!parsed.is_object() || !parsed.contains("characters") || !parsed["characters"].is_array()) {
    return absl::InternalError("--character: the simulator's town has no character list");
  }
  const nlohmann::json& characters = parsed["characters"];
  if (index >= characters.size() || !characters[index].contains("name") ||
      !characters[index]["name"].is_string()) {
    return absl::InvalidArgumentError(absl::StrCat("--character: ", index, " is not below the ",
                                                   characters.size(), " characters of the town"));
  }
  return characters[index]["name"].get<std::string>();
}

int Main(int argc, char** argv) {
  ::ella::DisableLockOrderChecks();
  ::ella::KeepFreedMemoryForReuse();
  std::vector<std::string> words(argv + 1, argv + argc);
  absl::StatusOr<cli::Args> args = cli::Args::Parse(words, {{"name",
                                                             "character",
                                                             "sim",
                                                             "memory",
                                                             "token",
                                                             "token-file",
                                                             "backbone",
                                                             "llm-url",
                                                             "llm-model",
                                                             "llm-key-env",
                                                             "llm-trace",
                                                             "memory-mode",
                                                             "coela-window",
                                                             "react-interval-s",
                                                             "integrate-every",
                                                             "voxel-batch-frames",
                                                             "width",
                                                             "height",
                                                             "steps",
                                                             "stats",
                                                             "log-level"},
                                                            {"help"}});
  if (!args.ok()) {
    std::cerr << "ella-agent: " << args.status().message() << "\n\n" << kUsage;
    return 2;
  }
  if (args->Has("help")) {
    std::cout << kUsage;
    return 0;
  }
  const auto fail = [](const absl::Status& s) {
    std::cerr << "ella-agent: " << s.message() << "\n";
    return 2;
  };
  AgentConfig config;
  config.name = args->GetOr("name", "");
  config.sim_target = args->GetOr("sim", config.sim_target);
  if (args->Has("character")) {
    absl::StatusOr<double> index = args->GetNumber("character", 0);
    if (!index.ok() || *index < 0 || *index != static_cast<size_t>(*index) ||
        !config.name.empty()) {
      return fail(
          absl::InvalidArgumentError("--character: a character number from 0, instead of --name"));
    }
    absl::StatusOr<std::string> name =
        CharacterName(config.sim_target, static_cast<size_t>(*index), absl::Seconds(60));
    if (!name.ok()) return fail(name.status());
    config.name = *name;
  }
  if (config.name.empty()) {
    return fail(absl::InvalidArgumentError("--name (or --character): required"));
  }
  config.memory_target = args->GetOr("memory", config.memory_target);
  config.token = args->GetOr("token", "");
  if (const std::string path = args->GetOr("token-file", ""); !path.empty()) {
    std::ifstream in(path);
    if (!std::getline(in, config.token) || config.token.empty() || args->Has("token")) {
      return fail(absl::InvalidArgumentError(absl::StrCat("--token-file: cannot read a token from ",
                                                          path, " (or --token given too)")));
    }
  }
  absl::StatusOr<MemoryMode> mode = ParseMemoryMode(args->GetOr("memory-mode", "ella"));
  if (!mode.ok()) return fail(mode.status());
  config.recall.mode = *mode;
  absl::StatusOr<double> window = args->GetNumber("coela-window", 20);
  absl::StatusOr<double> react = args->GetNumber("react-interval-s", 300);
  absl::StatusOr<double> every = args->GetNumber("integrate-every", 1);
  absl::StatusOr<double> batch = args->GetNumber("voxel-batch-frames", config.voxel_batch_frames);
  absl::StatusOr<double> width = args->GetNumber("width", 128);
  absl::StatusOr<double> height = args->GetNumber("height", 128);
  absl::StatusOr<double> steps = args->GetNumber("steps", -1);
  for (const auto* n : {&window, &react, &every, &batch, &width, &height, &steps}) {
    if (!n->ok()) return fail(n->status());
  }
  config.recall.window = static_cast<size_t>(std::max(1.0, *window));
  config.react_interval = absl::Seconds(*react);
  config.integrate_every = static_cast<int>(*every);
  config.voxel_batch_frames = static_cast<int>(*batch);
  config.camera_width = static_cast<uint32_t>(*width);
  config.camera_height = static_cast<uint32_t>(*height);
  spdlog::set_level(spdlog::level::from_str(args->GetOr("log-level", "info")));

  std::unique_ptr<Backbone> backbone;
  const std::string kind = args->GetOr("backbone", "rules");
  if (kind == "rules") {
    backbone = MakeRulesBackbone();
  } else if (kind == "openai") {
    OpenAiConfig llm;
    llm.base_url = args->GetOr("llm-url", "");
    llm.model = args->GetOr("llm-model", "");
    llm.api_key_env = args->GetOr("llm-key-env", llm.api_key_env);
    llm.trace_path = args->GetOr("llm-trace", "");
    absl::StatusOr<std::unique_ptr<Backbone>> made = MakeOpenAiBackbone(llm);
    if (!made.ok()) {
      return fail(absl::InvalidArgumentError(
          absl::StrCat("--backbone openai: ", made.status().message(),
                       " (give --llm-url http://HOST:PORT/v1 and --llm-model NAME)")));
    }
    backbone = *std::move(made);
  } else {
    return fail(absl::InvalidArgumentError(
        absl::StrCat("--backbone: \"", kind, "\" is not one of rules, openai")));
  }

  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  absl::StatusOr<std::unique_ptr<Agent>> agent = Agent::Start(config, std::move(backbone), &g_stop);
  if (!agent.ok()) return fail(agent.status());
  absl::Status ran = (*agent)->Run(static_cast<int64_t>(*steps));
  if (!ran.ok()) spdlog::error("{}: {}", config.name, ran.ToString());
  if (absl::Status flushed = (*agent)->Flush(); !flushed.ok()) {
    spdlog::error("{}: {} writes never reached the memory server: {}", config.name,
                  (*agent)->stats().pending_writes, flushed.ToString());
    ran.Update(flushed);
  }
  if (absl::Status left = (*agent)->Leave(); !left.ok()) {
    spdlog::warn("{}: leaving the simulator: {}", config.name, left.ToString());
  }
  if (const std::string path = args->GetOr("stats", ""); !path.empty()) {
    std::ofstream(path) << StatsJson(**agent, config);
  }
  spdlog::info("{}: stopped after {} steps", config.name, (*agent)->stats().steps);
  return ran.ok() ? 0 : 1;
}

}  // namespace
}  // namespace ella::agent

int main(int argc, char** argv) { return ella::agent::Main(argc, argv); }
