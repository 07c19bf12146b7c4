#pragma once

// The paper's experiment as one run: a memory server (started here, or one already running), the
// simulator on a town, one ella-agent process per character; stage 1 for `hours`, then the
// evaluation on the next morning with the agents keeping their memory; a report and a summary.
#include <atomic>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "town.h"
#include "town_generator.h"

namespace ella::community {

struct CommunityConfig {
  std::string out_dir;            ///< report.json, summary.md, town.json, logs/, agents/
  std::string town_path;          ///< a town file; empty: generate one from `generate`
  sim::GeneratorConfig generate;  ///< the town to generate when no file is given
  double hours = 9;               ///< stage 1, simulated hours (the paper: 9)
  std::string evaluation = "influence_battle";  ///< or leadership_quest; "" none
  double evaluation_hours = 0;         ///< 0: the evaluation's own length (6 h or 3 h), else scaled
  std::string memory_target;           ///< a running ella-memory-server; empty: start one
  std::string token;                   ///< its bearer token, if any
  std::string memory_mode = "ella";    ///< ella, generative-agents or coela
  uint32_t width = 128, height = 128;  ///< every agent's camera
  double step_deadline_s = 10;         ///< the simulator's per-step deadline
  std::string bin_dir;                 ///< where ella-sim, ella-agent and the server are
  /// The agents' backbone: "rules" (offline) or "openai", an OpenAI-compatible chat endpoint
  /// at llm_url serving llm_model; then every agent's prompts and answers are traced to
  /// OUT/agents/NAME.llm.jsonl.
  std::string backbone = "rules";
  std::string llm_url, llm_model;
  std::string llm_key_env;  ///< the environment variable with the endpoint's API key; "": none
  /// For a stage 1 alone (no evaluation, the memory server started here): at its end the world
  /// goes to OUT/world.json and a checkpoint of the memory to DIR/memory-data for each DIR.
  std::vector<std::string> fork_to;
  /// Begins from the end of such a stage 1, in its directory (world.json, report.json); this
  /// run's OUT/memory-data must hold its checkpoint. Only the evaluation runs: the agent
  /// processes start again on the evening stage 1 ended (their memory is on the server), and
  /// the simulator skips to the next morning after their first step, as in one run.
  std::string resume_from;
};

/// What one part of an experiment cost: the part's wall time and its processes' CPU time.
struct PartCost {
  std::string part;  ///< "stage1", or the evaluation
  double wall_s = 0, cpu_s = 0;
};

/// Runs the community until the evaluation ends (or stage 1 does, without one), or `*stop` is
/// set (Ctrl-C): then every process is ended and the partial results are written.
absl::Status RunCommunity(const CommunityConfig& config, const std::atomic<bool>* stop);

/// Several evaluations after one stage 1: stage 1 in OUT/stage1, then each evaluation in
/// OUT/EVALUATION from its end (`config.evaluation` is ignored). With a memory server given
/// (`memory_target`), whose data cannot be checkpointed here, each evaluation is one whole
/// run with its own stage 1 instead. The cost of each part, in the order run.
absl::StatusOr<std::vector<PartCost>> RunEvaluations(const CommunityConfig& config,
                                                     const std::vector<std::string>& evaluations,
                                                     const std::atomic<bool>* stop);

}  // namespace ella::community
