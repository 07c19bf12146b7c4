#include "community_report.h"

#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace ella::community {
namespace {

using json = nlohmann::json;

}  // namespace

json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_discarded() ? json(nullptr) : j;
}

json ReportOf(const RunFacts& run, const json& evaluation, const json& agents) {
  return {{"town", run.town},
          {"memory_mode", run.memory_mode},
          {"evaluation", run.evaluation},
          {"stage1_hours", run.hours},
          {"steps", run.steps},
          {"wall_s", run.wall_s},
          {"partial", run.partial},
          {"backbone", run.backbone},
          {"evaluation_report", evaluation},
          {"agents", agents}};
}

std::string SummaryOf(const json& report) {
  std::string md = absl::StrCat("# Community run: ", report.value("town", ""), ", ",
                                report.value("memory_mode", ""), " memory, ",
                                report.value("backbone", "rules"), " backbone\n\n");
  const std::string partial = report.value("partial", false) ? " (stopped early: partial)" : "";
  const std::string stage1_from = report.value("stage1_from", "");
  if (stage1_from.empty()) {
    absl::StrAppend(
        &md, absl::StrFormat("Stage 1: %.2f simulated hours; %d steps in all in %.0f s%s.\n\n",
                             report.value("stage1_hours", 0.0), report.value("steps", int64_t{0}),
                             report.value("wall_s", 0.0), partial));
  } else {
    const int64_t first = report.value("first_step", int64_t{0});
    absl::StrAppend(
        &md,
        absl::StrFormat("Stage 1: %.2f simulated hours, lived once in %s and shared by the "
                        "evaluations; this evaluation: steps %d to %d in %.0f s%s. The "
                        "agents' counts below are the evaluation's (stage 1's are in its "
                        "summary).\n\n",
                        report.value("stage1_hours", 0.0), stage1_from, first,
                        report.value("steps", int64_t{0}), report.value("wall_s", 0.0), partial));
  }
  const json& e = report["evaluation_report"];
  if (e.is_object()) {
    const std::string kind = e.value("scenario", "");
    const json conversations = e.value("conversations", json::object());
    md += "| Method | Show-up rate | Conversations | Completion rate | Conversations |\n";
    md += "|---|---|---|---|---|\n";
    if (kind == "influence_battle") {
      absl::StrAppend(
          &md,
          absl::StrFormat("| %s | %.1f%% | %d | | |\n", report.value("memory_mode", ""),
                          100 * e.value("show_up_rate", 0.0), conversations.value("count", 0)));
    } else {
      absl::StrAppend(
          &md,
          absl::StrFormat("| %s | | | %.1f%% | %d |\n", report.value("memory_mode", ""),
                          100 * e.value("completion_rate", 0.0), conversations.value("count", 0)));
    }
    absl::StrAppend(&md, "\nEvaluation: ", kind,
                    e.value("finished", false) ? "" : " (not finished)", ", from ",
                    e.value("start_time", ""), " to ", e.value("end_time", ""), ".\n\n");
  }
  md +=
      "| Agent | Steps | Events | Episodic KB | Semantic KB | Spatial KB | Conversations | "
      "Memory calls | Step p50 / p99 (ms) |\n";
  md += "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, a] : report["agents"].items()) {
    // An agent that ended before writing its stats file has null stats.
    json stats = a.value("stats", json());
    if (!stats.is_object()) stats = json::object();
    const json total = stats.value("total_ms", json::object());
    absl::StrAppend(
        &md,
        absl::StrFormat("| %s | %d | %d | %.0f | %.0f | %.0f | %d | %d | %.1f / %.1f |\n", name,
                        stats.value("steps", 0), a.value("events", 0),
                        a.value("episodic_bytes", 0.0) / 1024,
                        a.value("semantic_bytes", 0.0) / 1024, a.value("spatial_bytes", 0.0) / 1024,
                        stats.value("conversations", 0), stats.value("memory_calls_total", 0),
                        total.value("p50", 0.0), total.value("p99", 0.0)));
  }
  return md;
}

}  // namespace ella::community
