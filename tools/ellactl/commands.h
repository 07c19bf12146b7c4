#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "args.h"
#include "ella/client/memory_client.h"
#include "ella/client/shard_fanout.h"

namespace ella::tools {

/// -k when a command that ranks is not given one.
inline constexpr uint32_t kDefaultTopK = 10;

/// What every ellactl command gets besides its arguments.
struct CommandContext {
  client::MemoryClient* client = nullptr;
  /// --shards: every shard of a sharded deployment, for the commands that span agents;
  /// nullptr when not given (they then ask --server alone).
  client::ShardFanout* shards = nullptr;
  bool json = false;     ///< --json: machine-readable output, one JSON object per line
  bool vectors = false;  ///< --vectors: include embeddings and image bytes in event output
  std::ostream* out = nullptr;
};

/// One verb of ellactl, e.g. "events add".
struct Command {
  std::string name;         ///< "agents create"
  std::string usage;        ///< positional arguments and options
  std::string summary;      ///< one line
  cli::OptionSpec options;  ///< the command's own options (global ones are added)
  std::function<absl::Status(const cli::Args&, CommandContext&)> run;
};

std::vector<Command> AdminCommands();
std::vector<Command> AgentCommands();
std::vector<Command> EventCommands();
std::vector<Command> GraphCommands();
std::vector<Command> KnowledgeCommands();
std::vector<Command> RetrieveCommands();
std::vector<Command> SpatialCommands();

/// Prints an event for people (one table row) or scripts (JSON line).
void PrintEvents(const std::vector<ella::memory::v1::Event>& events, CommandContext& ctx);

/// Usage error: the command line itself is wrong (exit status 2, with the command's usage).
absl::Status UsageError(absl::string_view message);
bool IsUsageError(const absl::Status& status);

}  // namespace ella::tools
