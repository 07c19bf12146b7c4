#pragma once

// The Ella agent: one character per process, a client of the simulator and of the shared memory
// server. Each Step is one simulated second: perceive (voxels and objects into spatial memory,
// events into episodic memory), follow the day's schedule (planned each morning with commute
// times from the agent's own map), react when something new arrives or θ_react has passed,
// converse, and navigate with PlanPath. See agent/README.md.
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "ella/agent/backbone.h"

namespace ella::agent {

/// The memory configurations compared with one backbone (see recall.h).
enum class MemoryMode { kElla, kGenerativeAgents, kCoela };
const char* MemoryModeName(MemoryMode mode);  ///< "ella", "generative-agents", "coela"
/// INVALID_ARGUMENT naming the accepted values for anything else.
absl::StatusOr<MemoryMode> ParseMemoryMode(absl::string_view name);

struct RecallConfig {
  MemoryMode mode = MemoryMode::kElla;
  uint32_t top_events = 10;              ///< events per decision
  uint32_t top_items = 40;               ///< knowledge items per decision (ella)
  uint32_t stream_candidates = 50;       ///< generative-agents: events re-ranked per decision
  double stream_decay_per_hour = 0.005;  ///< generative-agents: recency 0.995 per hour
  size_t window = 20;                    ///< coela: the last N observations and messages
};

struct AgentConfig {
  std::string name;                               ///< the character to play (the town's name)
  std::string sim_target = "127.0.0.1:50061";     ///< ella-sim serve
  std::string memory_target = "127.0.0.1:50051";  ///< ella-memory-server
  std::string token;                              ///< the memory server's bearer token, if any
  RecallConfig recall;
  absl::Duration react_interval = absl::Seconds(300);  ///< θ_react: react at least this often
  int integrate_every = 1;  ///< integrate every N-th frame into spatial memory (1: the paper)
  /// Frames whose voxels are summed into one IntegrateVoxels call (1: a call per frame).
  /// Consecutive frames see mostly the same blocks, so the server reads and rewrites each block
  /// once per batch instead of once per frame; the batch is sent early before every path plan,
  /// on entering another place and at Flush, so nothing is lost and plans see every frame.
  /// 10 rather than 5 halves the server's block rewrites again (1.5 h of the paper-scale
  /// community: 16 312 -> 8 226 calls).
  int voxel_batch_frames = 10;
  /// A batch is also sent once it holds this many blocks (below the server's per-call limit).
  size_t voxel_batch_max_blocks = 8192;
  uint32_t camera_width = 128, camera_height = 128;
  int goal_check_every = 60;  ///< steps between looks at the community goal (GetCharacter)
  int silence_steps = 6;      ///< a conversation ends after this many steps without a reply
  absl::Duration commute_margin = absl::Minutes(2);  ///< leave this much before the walk needs
  /// PlanPath's weighted A*: above the unknown cells' cost (5) over the heuristic's 1.39 per
  /// cell, so a path through unmapped parts of town does not flood the search.
  double heuristic_weight = 5;
  absl::Duration give_up_after = absl::Minutes(2);  ///< retries of an unreachable server
  bool images = true;  ///< attach the frame to visual events (ella mode)
};

/// Where one step's time went, milliseconds.
struct StepTiming {
  double perception = 0;  ///< the frame to voxels and object candidates
  double memory = 0;      ///< memory server calls
  double decision = 0;    ///< backbone calls
  double total = 0;       ///< the whole step but the simulator's Step (which waits for others)
};

struct AgentStats {
  int64_t steps = 0;
  uint64_t events_written = 0;
  uint64_t conversations = 0;  ///< ended, summarised
  uint64_t reactions = 0;      ///< React calls
  uint64_t schedules = 0;      ///< Schedule calls
  uint64_t path_plans = 0;
  uint64_t invalid_actions = 0;                  ///< FAIL answers from the simulator
  uint64_t pending_writes = 0;                   ///< writes waiting for the memory server to answer
  std::map<std::string, uint64_t> memory_calls;  ///< by RPC
  std::set<std::string> scheduled_places;        ///< every place a schedule named, all days
  std::vector<StepTiming> timings;               ///< one per step
  BackboneStats backbone;
};

class Agent {
 public:
  /// Connects to both servers, joins the simulator, creates the agent in memory if it is new
  /// and imports its seed knowledge (once: a known seed adds nothing).
  static absl::StatusOr<std::unique_ptr<Agent>> Start(const AgentConfig& config,
                                                      std::unique_ptr<Backbone> backbone,
                                                      const std::atomic<bool>* stop = nullptr);
  ~Agent();

  /// One simulated second. False when the simulation has ended (the evaluation finished).
  absl::StatusOr<bool> Step();
  /// Steps until the simulation ends, `*stop` is set or `max_steps` (< 0: no limit) have run.
  absl::Status Run(int64_t max_steps = -1);
  /// Sends the writes still waiting for the memory server (retrying while it is away); the
  /// status of the first that still fails.
  absl::Status Flush();
  /// Leaves the simulator (the memory stays).
  absl::Status Leave();

  AgentStats stats() const;
  /// Today's schedule as planned (and revised).
  std::vector<Activity> schedule() const;
  const Character& character() const;
  /// Where the agent is after its last step: the place's name, "" outdoors.
  std::string place() const;

 private:
  class Impl;
  explicit Agent(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ella::agent
