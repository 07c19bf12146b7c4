#include "community_table.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "community_report.h"
#include "ella/base/status_macros.h"

namespace ella::community {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

/// One community run of the grid and what it measured.
struct RunRow {
  std::string town, mode, evaluation;
  int seed = 0;
  double metric = 0;  ///< show-up rate or completion rate
  int64_t conversations = 0;
  double wall_s = 0, cpu_s = 0;
  bool ok = false;  ///< finished with an evaluation report
};

/// Per town and mode, the mean over seeds of each evaluation's two numbers.
struct Cell {
  double show_up = 0, organiser_conversations = 0, completion = 0, conversations = 0;
  int influence_runs = 0, quest_runs = 0;
  double wall_s = 0, cpu_s = 0;
  int runs = 0;
};

std::string Percent(double sum, int n) {
  return n == 0 ? "-" : absl::StrFormat("%.1f%%", 100 * sum / n);
}
std::string Mean(double sum, int n) { return n == 0 ? "-" : absl::StrFormat("%.1f", sum / n); }

void WriteTables(const TableConfig& config, const std::vector<RunRow>& rows) {
  const fs::path out = config.out_dir;
  std::ofstream runs(out / "runs.csv");
  runs << "town,seed,memory_mode,evaluation,finished,metric,conversations,wall_s,cpu_s\n";
  std::map<std::pair<std::string, std::string>, Cell> cells;
  std::vector<std::pair<std::string, std::string>> order;
  for (const RunRow& r : rows) {
    runs << absl::StrFormat("%s,%d,%s,%s,%d,%.4f,%d,%.1f,%.1f\n", r.town, r.seed, r.mode,
                            r.evaluation, r.ok, r.metric, r.conversations, r.wall_s, r.cpu_s);
    const auto key = std::make_pair(r.town, r.mode);
    if (!cells.contains(key)) order.push_back(key);
    Cell& c = cells[key];
    c.wall_s += r.wall_s, c.cpu_s += r.cpu_s, ++c.runs;
    if (!r.ok) continue;
    if (r.evaluation == "influence_battle") {
      c.show_up += r.metric, c.organiser_conversations += r.conversations, ++c.influence_runs;
    } else {
      c.completion += r.metric, c.conversations += r.conversations, ++c.quest_runs;
    }
  }
  std::ofstream csv(out / "table.csv");
  csv << "town,memory_mode,influence_runs,show_up_rate,organiser_conversations,quest_runs,"
         "completion_rate,conversations,wall_s_per_run,cpu_s_per_run\n";
  std::string md = absl::StrFormat(
      "# Influence Battle and Leadership Quest\n\nMean over %d seed(s) per town; stage 1 %.2f "
      "simulated hours, %d agents, the offline rules backbone.\n\n"
      "| Town | Method | Show-up rate | Conversations | Completion rate | Conversations | "
      "Wall s / run | CPU s / run |\n|---|---|---|---|---|---|---|---|\n",
      config.seeds, config.run.hours, config.run.generate.agents);
  for (const auto& key : order) {
    const Cell& c = cells[key];
    const auto nan_or = [](double sum, int n) { return n == 0 ? NAN : sum / n; };
    csv << absl::StrFormat(
        "%s,%s,%d,%.4f,%.2f,%d,%.4f,%.2f,%.1f,%.1f\n", key.first, key.second, c.influence_runs,
        nan_or(c.show_up, c.influence_runs), nan_or(c.organiser_conversations, c.influence_runs),
        c.quest_runs, nan_or(c.completion, c.quest_runs), nan_or(c.conversations, c.quest_runs),
        c.wall_s / c.runs, c.cpu_s / c.runs);
    absl::StrAppend(&md, "| ", key.first, " | ", key.second, " | ",
                    Percent(c.show_up, c.influence_runs), " | ",
                    Mean(c.organiser_conversations, c.influence_runs), " | ",
                    Percent(c.completion, c.quest_runs), " | ", Mean(c.conversations, c.quest_runs),
                    " | ", absl::StrFormat("%.0f", c.wall_s / c.runs), " | ",
                    absl::StrFormat("%.0f", c.cpu_s / c.runs), " |\n");
  }
  md +=
      "\nShow-up rate: agents present at a party during it; Conversations (Influence Battle): "
      "those with an organiser; Completion rate: items delivered of those asked; "
      "Conversations (Leadership Quest): all. Wall and CPU per run: the evaluation's own plus an "
      "equal share of the stage 1 the evaluations share. Each run's report is in runs/.\n";
  std::ofstream(out / "table.md") << md;
}

}  // namespace

absl::Status RunTable(const TableConfig& config, const std::atomic<bool>* stop) {
  if (config.out_dir.empty()) return absl::InvalidArgumentError("--out: required");
  if (config.towns.empty()) return absl::InvalidArgumentError("--towns: at least one town");
  if (config.memory_modes.empty())
    return absl::InvalidArgumentError("--memory-modes: at least one mode");
  if (config.seeds < 1) return absl::InvalidArgumentError("--seeds: at least 1");
  std::error_code error;
  fs::create_directories(fs::path(config.out_dir) / "runs", error);
  if (error)
    return absl::PermissionDeniedError(absl::StrCat(config.out_dir, ": ", error.message()));
  // Every town of the grid is generated once first: a preset that cannot be built at this size
  // fails now, not hours into the grid.
  for (sim::TownPreset town : config.towns) {
    for (int seed = 1; seed <= config.seeds; ++seed) {
      sim::GeneratorConfig generate = config.run.generate;
      generate.preset = town;
      generate.seed = static_cast<uint64_t>(seed);
      if (absl::StatusOr<sim::Town> built = sim::GenerateTown(generate); !built.ok()) {
        return absl::InvalidArgumentError(absl::StrCat("--towns ", sim::TownPresetName(town),
                                                       ", seed ", seed, ": ",
                                                       built.status().message()));
      }
    }
  }
  std::vector<RunRow> rows;
  const size_t total = config.towns.size() * config.seeds * config.memory_modes.size();
  size_t done = 0;
  const bool shared = config.evaluations.size() > 1;
  for (sim::TownPreset town : config.towns) {
    for (int seed = 1; seed <= config.seeds; ++seed) {
      for (const std::string& mode : config.memory_modes) {
        if (stop != nullptr && stop->load()) {
          WriteTables(config, rows);
          return absl::OkStatus();
        }
        CommunityConfig run = config.run;
        run.town_path.clear();
        run.generate.preset = town;
        run.generate.seed = static_cast<uint64_t>(seed);
        run.memory_mode = mode;
        // One evaluation: one run; several: one stage 1 and each evaluation from its end.
        std::string name = absl::StrCat(sim::TownPresetName(town), "-seed", seed, "-", mode);
        if (!shared) absl::StrAppend(&name, "-", config.evaluations[0]);
        run.out_dir = (fs::path(config.out_dir) / "runs" / name).string();
        std::fprintf(stderr, "[ella-community table] community %zu/%zu: %s\n", ++done, total,
                     run.out_dir.c_str());
        ASSIGN_OR_RETURN(const std::vector<PartCost> costs,
                         RunEvaluations(run, config.evaluations, stop));
        // A shared stage 1 is charged to its evaluations in equal parts.
        PartCost stage1;
        for (const PartCost& c : costs)
          if (c.part == "stage1") stage1 = c;
        for (const PartCost& c : costs) {
          if (c.part == "stage1") continue;
          RunRow row{sim::TownPresetName(town), mode, c.part, seed};
          row.wall_s = c.wall_s + stage1.wall_s / config.evaluations.size();
          row.cpu_s = c.cpu_s + stage1.cpu_s / config.evaluations.size();
          const fs::path dir = shared ? fs::path(run.out_dir) / c.part : fs::path(run.out_dir);
          const json report = ReadJsonFile((dir / "report.json").string());
          const json e = report.is_object() ? report.value("evaluation_report", json()) : json();
          if (e.is_object() && !report.value("partial", true)) {
            row.ok = true;
            row.metric =
                e.value(c.part == "influence_battle" ? "show_up_rate" : "completion_rate", 0.0);
            row.conversations = e.value("conversations", json::object()).value("count", 0);
          }
          rows.push_back(row);
        }
        WriteTables(config, rows);  // after every community, so a long grid shows its progress
      }
    }
  }
  std::fprintf(stderr, "[ella-community table] wrote %s/table.md and table.csv\n",
               config.out_dir.c_str());
  return absl::OkStatus();
}

}  // namespace ella::community
