// ellactl: inspect and edit agent memories in an ella-memory-server from a shell.
#include <cstdlib>
#include <iostream>
#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "commands.h"
#include "ella/base/lock_order_checks.h"
#include "nearest_word.h"
#include "values.h"

namespace ella::tools {
namespace {

constexpr char kDefaultServer[] = "127.0.0.1:50051";
constexpr double kDefaultTimeoutSeconds = 30.0;

const cli::OptionSpec kGlobalOptions{
    {"server", "shards", "timeout", "token", "tls-ca", "tls-client-cert", "tls-client-key"},
    {"json", "vectors", "help", "tls"}};

std::vector<Command> AllCommands() {
  std::vector<Command> all = AgentCommands();
  for (auto* more : {&EventCommands, &RetrieveCommands, &KnowledgeCommands, &GraphCommands,
                     &SpatialCommands, &AdminCommands}) {
    std::vector<Command> commands = (*more)();
    all.insert(all.end(), commands.begin(), commands.end());
  }
  return all;
}

cli::OptionSpec Merge(cli::OptionSpec a, const cli::OptionSpec& b) {
  a.with_value.insert(b.with_value.begin(), b.with_value.end());
  a.switches.insert(b.switches.begin(), b.switches.end());
  return a;
}

void PrintUsage(const std::vector<Command>& commands, std::ostream& out) {
  out << "ellactl: inspect and edit agent memories in an ella-memory-server\n\n"
         "Usage: ellactl [--server HOST:PORT] [--token SECRET] [--timeout SECONDS] [--json] "
         "COMMAND\n\n"
         "Commands:\n";
  for (const Command& c : commands) out << "  " << c.name << "\n      " << c.summary << '\n';
  out << "\nGlobal options:\n"
         "  --server HOST:PORT  server address (default $ELLA_SERVER or "
      << kDefaultServer
      << ")\n"
         "  --shards HOST:PORT,...  every shard of a deployment sharded by agent (default\n"
         "                      $ELLA_SHARDS): agents list, admin tokens and admin checkpoint\n"
         "                      ask each shard; other commands go to --server (the proxy)\n"
         "  --timeout SECONDS   deadline per call (default 30)\n"
         "  --json              one JSON object per line (proto3 JSON mapping), for scripts\n"
         "  --vectors           include embeddings and image bytes in JSON event output\n"
         "  --token SECRET      bearer token (default $ELLA_TOKEN) for servers run with --auth\n"
         "  --tls               connect with TLS (implied by --tls-ca)\n"
         "  --tls-ca FILE       PEM CA certificates to verify the server with\n"
         "  --tls-client-cert FILE, --tls-client-key FILE   client certificate (PEM)\n"
         "Times: 2025-05-01T09:00:00Z, '2025-05-01 09:00' (UTC) or @UNIX_SECONDS.\n"
         "'ellactl COMMAND --help' shows a command's options.\n";
}

/// Names the word that is not a command (the family's second word when the first is a family,
/// as "creat" in "agents creat") and suggests the nearest command.
std::string UnknownCommandMessage(const std::vector<Command>& commands,
                                  const std::vector<std::string>& positional) {
  std::vector<std::string> first_words, in_family;
  for (const Command& c : commands) {
    const std::vector<std::string> words = absl::StrSplit(c.name, ' ');
    first_words.push_back(words[0]);
    if (words.size() > 1 && words[0] == positional[0]) in_family.push_back(c.name);
  }
  if (!in_family.empty()) {
    const std::string typed =
        positional.size() > 1 ? absl::StrCat(positional[0], " ", positional[1]) : positional[0];
    std::string message = positional.size() > 1
                              ? absl::StrCat("unknown command \"", typed, "\"")
                              : absl::StrCat("\"", typed, "\" needs a subcommand");
    if (std::optional<std::string> near = cli::NearestWord(typed, in_family);
        near && positional.size() > 1) {
      return absl::StrCat(message, "; did you mean \"", *near, "\"?");
    }
    return absl::StrCat(message, ": ", absl::StrJoin(in_family, ", "));
  }
  std::string message = absl::StrCat("unknown command \"", positional[0], "\"");
  if (std::optional<std::string> near = cli::NearestWord(positional[0], first_words)) {
    absl::StrAppend(&message, "; did you mean \"", *near, "\"?");
  }
  return message;
}

void PrintCommandUsage(const Command& c, std::ostream& out) {
  out << "Usage: ellactl " << c.name << ' ' << c.usage << "\n  " << c.summary << '\n';
}

int Main(int argc, char** argv) {
  const std::vector<std::string> words(argv + 1, argv + argc);
  const std::vector<Command> commands = AllCommands();
  cli::OptionSpec everything = kGlobalOptions;
  for (const Command& c : commands) everything = Merge(everything, c.options);

  absl::StatusOr<cli::Args> loose = cli::Args::Parse(words, everything);
  if (!loose.ok()) {
    std::cerr << "ellactl: " << loose.status().message() << "\n";
    return 2;
  }
  const std::vector<std::string>& positional = loose->positional();
  const Command* command = nullptr;
  size_t name_words = 0;
  for (const Command& c : commands) {
    const std::vector<std::string> name = absl::StrSplit(c.name, ' ');
    if (positional.size() >= name.size() &&
        std::equal(name.begin(), name.end(), positional.begin())) {
      command = &c;
      name_words = name.size();
    }
  }
  if (command == nullptr) {
    if (loose->Has("help") || positional.empty()) {
      PrintUsage(commands, loose->Has("help") ? std::cout : std::cerr);
      return loose->Has("help") ? 0 : 2;
    }
    std::cerr << "ellactl: " << UnknownCommandMessage(commands, positional)
              << "\n'ellactl --help' lists the commands.\n";
    return 2;
  }
  if (loose->Has("help")) {
    PrintCommandUsage(*command, std::cout);
    return 0;
  }
  absl::StatusOr<cli::Args> args = cli::Args::Parse(words, Merge(kGlobalOptions, command->options));
  if (!args.ok()) {
    std::cerr << "ellactl " << command->name << ": " << args.status().message() << "\n";
    PrintCommandUsage(*command, std::cerr);
    return 2;
  }
  args->DropLeadingPositional(name_words);  // the command sees only its own arguments

  client::ClientConfig config;
  const char* env_server = std::getenv("ELLA_SERVER");
  config.target = args->Get("server").value_or(env_server != nullptr ? env_server : kDefaultServer);
  double timeout = kDefaultTimeoutSeconds;
  if (std::optional<std::string> t = args->Get("timeout")) {
    absl::StatusOr<double> v = ParseDouble(*t, "timeout");
    if (!v.ok() || *v <= 0) {
      std::cerr << "ellactl: --timeout must be a positive number of seconds\n";
      return 2;
    }
    timeout = *v;
  }
  config.deadline = std::chrono::milliseconds(static_cast<int64_t>(timeout * 1000));
  const char* env_token = std::getenv("ELLA_TOKEN");
  config.token = args->Get("token").value_or(env_token != nullptr ? env_token : "");
  config.tls_ca_file = args->Get("tls-ca").value_or("");
  config.tls_client_cert_file = args->Get("tls-client-cert").value_or("");
  config.tls_client_key_file = args->Get("tls-client-key").value_or("");
  config.tls = args->Has("tls") || !config.tls_ca_file.empty();
  client::MemoryClient client(config);
  CommandContext ctx{&client, nullptr, args->Has("json"), args->Has("vectors"), &std::cout};
  const char* env_shards = std::getenv("ELLA_SHARDS");
  const std::string shard_list =
      args->Get("shards").value_or(env_shards != nullptr ? env_shards : "");
  std::unique_ptr<client::ShardFanout> shards;
  if (!shard_list.empty()) {
    const std::vector<std::string> addresses = absl::StrSplit(shard_list, ',', absl::SkipEmpty());
    shards = std::make_unique<client::ShardFanout>(addresses, config);
    ctx.shards = shards.get();
  }

  absl::Status status = command->run(*args, ctx);
  if (status.ok()) return 0;
  if (IsUsageError(status)) {
    std::cerr << "ellactl " << command->name << ": " << status.message() << "\n";
    PrintCommandUsage(*command, std::cerr);
    return 2;
  }
  std::cerr << "ellactl " << command->name << ": " << absl::StatusCodeToString(status.code())
            << ": " << status.message() << "\n";
  if (status.code() == absl::StatusCode::kUnauthenticated) {
    std::cerr << "  pass a token with --token or $ELLA_TOKEN\n";
  }
  if (status.code() == absl::StatusCode::kUnavailable ||
      status.code() == absl::StatusCode::kDeadlineExceeded) {
    std::cerr << "  is ella-memory-server running at " << (shards ? shard_list : config.target)
              << "?\n";
  }
  return 1;
}

}  // namespace
}  // namespace ella::tools

int main(int argc, char** argv) {
  ella::DisableLockOrderChecks();
  return ella::tools::Main(argc, argv);
}
