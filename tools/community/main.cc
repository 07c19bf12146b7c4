// ella-community: the paper's experiment as one command. See `ella-community --help`.
#include <atomic>
#include <csignal>
#include <iostream>

#include "absl/strings/str_cat.h"
#include "args.h"
#include "community_run.h"
#include "ella/base/lock_order_checks.h"

namespace {

constexpr const char* kUsage =
    "ella-community: the paper's experiment as one command\n\n"
    "  ella-community --out DIR [--town FILE | --preset dense_grid|old_town|sprawl --seed 1\n"
    "                 --agents 15 --groups 4 --size 600] [--hours 9]\n"
    "                 [--evaluation influence_battle|leadership_quest|none]\n"
    "                 [--evaluation-hours H] [--memory-mode ella|generative-agents|coela]\n"
    "                 [--memory HOST:PORT [--token T]] [--width 128 --height 128]\n"
    "                 [--step-deadline-s 10] [--bin-dir DIR]\n\n"
    "Starts a memory server (a fresh one in DIR/memory-data unless --memory names a running\n"
    "one), ella-sim serve on the town, and one ella-agent per character; runs stage 1 for\n"
    "--hours simulated hours, then the evaluation on the next morning (its own length, or\n"
    "--evaluation-hours with its times scaled), the agents keeping their memory. Writes\n"
    "DIR/report.json, DIR/summary.md, DIR/town.json, DIR/agents/*.json and DIR/logs/. A line per\n"
    "simulated 10 minutes on stderr. Ctrl-C ends every process and writes the partial results.\n";

std::atomic<bool> g_stop{false};

}  // namespace

int main(int argc, char** argv) {
  ella::DisableLockOrderChecks();
  using ella::cli::Args;
  absl::StatusOr<Args> args =
      Args::Parse(std::vector<std::string>(argv + 1, argv + argc),
                  {{"out", "town", "preset", "seed", "agents", "groups", "size", "hours",
                    "evaluation", "evaluation-hours", "memory-mode", "memory", "token", "width",
                    "height", "step-deadline-s", "bin-dir"},
                   {"help"}});
  if (!args.ok()) {
    std::cerr << "ella-community: " << args.status().message() << "\n\n" << kUsage;
    return 2;
  }
  if (args->Has("help")) {
    std::cout << kUsage;
    return 0;
  }
  const auto fail = [](const absl::Status& s) {
    std::cerr << "ella-community: " << s.message() << "\n";
    return 2;
  };
  ella::community::CommunityConfig config;
  config.out_dir = args->GetOr("out", "");
  config.town_path = args->GetOr("town", "");
  const std::string preset = args->GetOr("preset", "dense_grid");
  std::optional<ella::sim::TownPreset> parsed = ella::sim::ParseTownPreset(preset);
  if (!parsed) {
    return fail(absl::InvalidArgumentError(
        absl::StrCat("--preset: \"", preset, "\" is not one of dense_grid, old_town, sprawl")));
  }
  config.generate.preset = *parsed;
  struct Number {
    const char* name;
    double fallback;
    double value = 0;
  };
  Number numbers[] = {{"seed", 1},
                      {"agents", 15},
                      {"groups", 4},
                      {"size", 600},
                      {"hours", 9},
                      {"width", 128},
                      {"height", 128},
                      {"step-deadline-s", 10},
                      {"evaluation-hours", 0}};
  for (Number& n : numbers) {
    absl::StatusOr<double> v = args->GetNumber(n.name, n.fallback);
    if (!v.ok()) return fail(v.status());
    n.value = *v;
  }
  config.generate.seed = static_cast<uint64_t>(numbers[0].value);
  config.generate.agents = static_cast<int>(numbers[1].value);
  config.generate.groups = static_cast<int>(numbers[2].value);
  config.generate.size_m = numbers[3].value;
  config.hours = numbers[4].value;
  config.width = static_cast<uint32_t>(numbers[5].value);
  config.height = static_cast<uint32_t>(numbers[6].value);
  config.step_deadline_s = numbers[7].value;
  config.evaluation_hours = numbers[8].value;
  config.evaluation = args->GetOr("evaluation", "influence_battle");
  if (config.evaluation == "none") config.evaluation.clear();
  config.memory_mode = args->GetOr("memory-mode", "ella");
  config.memory_target = args->GetOr("memory", "");
  config.token = args->GetOr("token", "");
  config.bin_dir = args->GetOr("bin-dir", "");
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  if (absl::Status ran = ella::community::RunCommunity(config, &g_stop); !ran.ok())
    return fail(ran);
  return 0;
}
