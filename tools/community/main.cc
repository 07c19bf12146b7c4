// ella-community: the paper's experiment as one command. See `ella-community --help`.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "args.h"
#include "community_run.h"
#include "community_table.h"
#include "ella/base/lock_order_checks.h"
#include "ella/base/status_macros.h"

namespace {

constexpr const char* kUsage =
    "ella-community: the paper's experiment as one command\n\n"
    "  ella-community --out DIR [--town FILE | --preset dense_grid|old_town|sprawl --seed 1\n"
    "                 --agents 15 --groups 4 --size 600] [--hours 9]\n"
    "                 [--evaluation influence_battle|leadership_quest|both|none]\n"
    "                 [--evaluation-hours H] [--memory-mode ella|generative-agents|coela]\n"
    "                 [--memory HOST:PORT [--token T]] [--width 128 --height 128]\n"
    "                 [--step-deadline-s 10] [--bin-dir DIR]\n"
    "                 [--backbone rules|openai --llm-url http://HOST:PORT/v1 --llm-model M\n"
    "                  [--llm-key-env VAR]]\n"
    "  ella-community table --out DIR [--towns dense_grid,old_town,sprawl] [--seeds 1]\n"
    "                 [--memory-modes ella,generative-agents,coela]\n"
    "                 [--evaluation both|influence_battle|leadership_quest] [run options]\n\n"
    "Starts a memory server (a fresh one in DIR/memory-data unless --memory names a running\n"
    "one), ella-sim serve on the town, and one ella-agent per character; runs stage 1 for\n"
    "--hours simulated hours, then the evaluation on the next morning (its own length, or\n"
    "--evaluation-hours with its times scaled), the agents keeping their memory. Writes\n"
    "DIR/report.json, DIR/summary.md, DIR/news.png, DIR/memory.png, DIR/maps/*.png,\n"
    "DIR/town.json, DIR/agents/*.json and DIR/logs/. A line per simulated 10 minutes on stderr.\n"
    "Ctrl-C ends every process and writes the partial results. --evaluation both lives\n"
    "stage 1 once in DIR/stage1 (its world saved, its memory checkpointed) and runs each\n"
    "evaluation from there in DIR/influence_battle and DIR/leadership_quest, the agent\n"
    "processes starting again on that evening with their memory; with --memory HOST:PORT each\n"
    "evaluation has its own stage 1 instead.\n"
    "The backbone is the offline rules one unless --backbone openai names an OpenAI-compatible\n"
    "chat endpoint; each agent's prompts and answers then go to DIR/agents/NAME.llm.jsonl.\n\n"
    "table runs every town x seed x memory mode in turn under DIR/runs/ (each one stage 1 and\n"
    "its evaluations) and writes DIR/table.md, DIR/table.csv (means over seeds) and\n"
    "DIR/runs.csv (each evaluation run, wall and CPU).\n";

std::atomic<bool> g_stop{false};

/// The options of one run, shared by a single run and the table's runs.
absl::StatusOr<ella::community::CommunityConfig> RunConfigOf(const ella::cli::Args& args) {
  ella::community::CommunityConfig config;
  config.out_dir = args.GetOr("out", "");
  config.town_path = args.GetOr("town", "");
  const std::string preset = args.GetOr("preset", "dense_grid");
  std::optional<ella::sim::TownPreset> parsed = ella::sim::ParseTownPreset(preset);
  if (!parsed) {
    return absl::InvalidArgumentError(
        absl::StrCat("--preset: \"", preset, "\" is not one of dense_grid, old_town, sprawl"));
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
    absl::StatusOr<double> v = args.GetNumber(n.name, n.fallback);
    if (!v.ok()) return v.status();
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
  config.memory_mode = args.GetOr("memory-mode", "ella");
  config.memory_target = args.GetOr("memory", "");
  config.token = args.GetOr("token", "");
  config.bin_dir = args.GetOr("bin-dir", "");
  config.backbone = args.GetOr("backbone", "rules");
  config.llm_url = args.GetOr("llm-url", "");
  config.llm_model = args.GetOr("llm-model", "");
  config.llm_key_env = args.GetOr("llm-key-env", "");
  if (config.backbone == "openai") {
    if (config.llm_url.empty() || config.llm_model.empty()) {
      return absl::InvalidArgumentError(
          "--backbone openai: give --llm-url http://HOST:PORT/v1 and --llm-model NAME");
    }
  } else if (config.backbone != "rules") {
    return absl::InvalidArgumentError(
        absl::StrCat("--backbone: \"", config.backbone, "\" is not one of rules, openai"));
  } else if (!config.llm_url.empty() || !config.llm_model.empty()) {
    return absl::InvalidArgumentError("--llm-url and --llm-model need --backbone openai");
  }
  return config;
}

/// INVALID_ARGUMENT naming `flag` unless `mode` is one of the agents' memory modes.
absl::Status CheckMemoryMode(absl::string_view mode, absl::string_view flag) {
  if (mode == "ella" || mode == "generative-agents" || mode == "coela") return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(flag, ": \"", mode, "\" is not one of ella, generative-agents, coela"));
}

/// "both" is the two evaluations, one run each; "none" is stage 1 alone.
absl::StatusOr<std::vector<std::string>> EvaluationsOf(const std::string& evaluation) {
  if (evaluation == "both") return std::vector<std::string>{"influence_battle", "leadership_quest"};
  if (evaluation == "none") return std::vector<std::string>{""};
  if (evaluation == "influence_battle" || evaluation == "leadership_quest")
    return std::vector<std::string>{evaluation};
  return absl::InvalidArgumentError(
      absl::StrCat("--evaluation: \"", evaluation,
                   "\" is not one of influence_battle, leadership_quest, both, none"));
}

absl::Status Table(const ella::cli::Args& args) {
  ella::community::TableConfig table;
  ASSIGN_OR_RETURN(table.run, RunConfigOf(args));
  table.out_dir = table.run.out_dir;
  for (absl::string_view town :
       absl::StrSplit(args.GetOr("towns", "dense_grid,old_town,sprawl"), ',', absl::SkipEmpty())) {
    std::optional<ella::sim::TownPreset> preset = ella::sim::ParseTownPreset(std::string(town));
    if (!preset) {
      return absl::InvalidArgumentError(
          absl::StrCat("--towns: \"", town, "\" is not one of dense_grid, old_town, sprawl"));
    }
    table.towns.push_back(*preset);
  }
  for (absl::string_view mode : absl::StrSplit(
           args.GetOr("memory-modes", "ella,generative-agents,coela"), ',', absl::SkipEmpty())) {
    RETURN_IF_ERROR(CheckMemoryMode(mode, "--memory-modes"));
    table.memory_modes.emplace_back(mode);
  }
  ASSIGN_OR_RETURN(const double seeds, args.GetNumber("seeds", 1));
  table.seeds = static_cast<int>(seeds);
  ASSIGN_OR_RETURN(table.evaluations, EvaluationsOf(args.GetOr("evaluation", "both")));
  if (table.evaluations.front().empty())
    return absl::InvalidArgumentError("--evaluation: the table needs an evaluation, not none");
  return ella::community::RunTable(table, &g_stop);
}

absl::Status Single(const ella::cli::Args& args) {
  ASSIGN_OR_RETURN(ella::community::CommunityConfig config, RunConfigOf(args));
  ASSIGN_OR_RETURN(const std::vector<std::string> evaluations,
                   EvaluationsOf(args.GetOr("evaluation", "influence_battle")));
  RETURN_IF_ERROR(CheckMemoryMode(config.memory_mode, "--memory-mode"));
  ASSIGN_OR_RETURN(const std::vector<ella::community::PartCost> costs,
                   ella::community::RunEvaluations(config, evaluations, &g_stop));
  for (const ella::community::PartCost& c : costs)
    std::fprintf(stderr, "[ella-community] %s: %.0f s, %.0f CPU-s\n", c.part.c_str(), c.wall_s,
                 c.cpu_s);
  return absl::OkStatus();
}

}  // namespace

int main(int argc, char** argv) {
  ella::DisableLockOrderChecks();
  using ella::cli::Args;
  absl::StatusOr<Args> args = Args::Parse(std::vector<std::string>(argv + 1, argv + argc),
                                          {{"out",         "town",
                                            "preset",      "seed",
                                            "agents",      "groups",
                                            "size",        "hours",
                                            "evaluation",  "evaluation-hours",
                                            "memory-mode", "memory",
                                            "token",       "width",
                                            "height",      "step-deadline-s",
                                            "bin-dir",     "towns",
                                            "seeds",       "memory-modes",
                                            "backbone",    "llm-url",
                                            "llm-model",   "llm-key-env"},
                                           {"help"}});
  if (!args.ok()) {
    std::cerr << "ella-community: " << args.status().message() << "\n\n" << kUsage;
    return 2;
  }
  if (args->Has("help")) {
    std::cout << kUsage;
    return 0;
  }
  const std::vector<std::string>& words = args->positional();
  if (words.size() > 1 || (words.size() == 1 && words[0] != "table")) {
    std::cerr << "ella-community: unknown command \"" << words[0] << "\" (the one command is "
              << "table)\n\n"
              << kUsage;
    return 2;
  }
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  const absl::Status ran = words.empty() ? Single(*args) : Table(*args);
  if (!ran.ok()) {
    std::cerr << "ella-community: " << ran.message() << "\n";
    return 2;
  }
  return 0;
}
