// ellactl admin tokens create|list|revoke, ellactl admin checkpoint, ellactl admin
// export|import
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "commands.h"
#include "ella/base/status_macros.h"
#include "output.h"
#include "values.h"

namespace ella::tools {
namespace {

namespace v1 = ::ella::memory::v1;

const char* RoleName(v1::Role role) {
  switch (role) {
    case v1::ROLE_AGENT:
      return "agent";
    case v1::ROLE_OBSERVER:
      return "observer";
    case v1::ROLE_ADMIN:
      return "admin";
    default:
      return "unspecified";
  }
}

absl::Status CreateToken(const cli::Args& args, CommandContext& ctx) {
  if (!args.positional().empty()) return UsageError("unexpected argument");
  const std::optional<std::string> role = args.Get("role");
  v1::CreateTokenRequest request;
  if (role == "agent") {
    request.set_role(v1::ROLE_AGENT);
  } else if (role == "observer") {
    request.set_role(v1::ROLE_OBSERVER);
  } else if (role == "admin") {
    request.set_role(v1::ROLE_ADMIN);
  } else {
    return UsageError("--role must be agent, observer or admin");
  }
  request.set_name(args.Get("name").value_or(""));
  for (const std::string& agent : args.GetAll("agent")) request.add_agent_ids(agent);
  ASSIGN_OR_RETURN(v1::CreateTokenResponse created, ctx.shards != nullptr
                                                        ? ctx.shards->CreateToken(request)
                                                        : ctx.client->CreateToken(request));
  if (ctx.json) {
    *ctx.out << ToJsonLine(created) << '\n';
    return absl::OkStatus();
  }
  *ctx.out << "created " << RoleName(created.token().role()) << " token "
           << created.token().token_id() << "\nsecret (shown once; pass it as --token or "
           << "ELLA_TOKEN):\n"
           << created.secret() << '\n';
  return absl::OkStatus();
}

absl::Status ListTokens(const cli::Args& args, CommandContext& ctx) {
  if (!args.positional().empty()) return UsageError("unexpected argument");
  ASSIGN_OR_RETURN(v1::ListTokensResponse listed,
                   ctx.shards != nullptr ? ctx.shards->ListTokens()
                                         : ctx.client->ListTokens(v1::ListTokensRequest()));
  if (ctx.json) {
    for (const v1::AccessToken& t : listed.tokens()) *ctx.out << ToJsonLine(t) << '\n';
    for (const std::string& id : listed.revoked_token_ids()) {
      *ctx.out << nlohmann::json{{"revokedTokenId", id}}.dump() << '\n';
    }
    return absl::OkStatus();
  }
  Table table({"TOKEN_ID", "ROLE", "AGENTS", "NAME", "CREATED"});
  for (const v1::AccessToken& t : listed.tokens()) {
    std::string agents;
    for (const std::string& a : t.agent_ids())
      absl::StrAppend(&agents, agents.empty() ? "" : ",", a);
    if (agents.empty()) agents = t.role() == v1::ROLE_AGENT ? "-" : "(all)";
    table.AddRow({t.token_id(), RoleName(t.role()), agents, t.name(), FormatTime(t.created_at())});
  }
  table.Print(*ctx.out);
  if (listed.revoked_token_ids_size() > 0) {
    *ctx.out << "revoked signed tokens: " << absl::StrJoin(listed.revoked_token_ids(), " ") << '\n';
  }
  return absl::OkStatus();
}

absl::Status RevokeToken(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 1) return UsageError("expected exactly one TOKEN_ID");
  RETURN_IF_ERROR(ctx.shards != nullptr ? ctx.shards->RevokeToken(args.positional()[0])
                                        : ctx.client->RevokeToken(args.positional()[0]));
  if (ctx.json) {
    *ctx.out << nlohmann::json{{"revoked", args.positional()[0]}}.dump() << '\n';
  } else {
    *ctx.out << "revoked " << args.positional()[0] << '\n';
  }
  return absl::OkStatus();
}

absl::Status SyncRevocations(const cli::Args& args, CommandContext& ctx) {
  if (!args.positional().empty()) return UsageError("unexpected argument");
  if (ctx.shards == nullptr) return UsageError("--shards HOST:PORT,... is required");
  ASSIGN_OR_RETURN(size_t copied, ctx.shards->SyncRevocations());
  if (ctx.json) {
    *ctx.out << nlohmann::json{{"copied", copied}}.dump() << '\n';
  } else {
    *ctx.out << "copied " << copied << " revocations; every shard of " << ctx.shards->size()
             << " now holds all of them\n";
  }
  return absl::OkStatus();
}

absl::Status Rebalance(const cli::Args& args, CommandContext& ctx) {
  if (!args.positional().empty()) return UsageError("unexpected argument");
  if (ctx.shards == nullptr || !args.Get("server")) {
    return UsageError(
        "--shards (every shard, the new one included) and --server (the proxy) "
        "are required");
  }
  const bool dry_run = args.Has("dry-run");
  ASSIGN_OR_RETURN(std::vector<client::ShardFanout::Move> moves,
                   ctx.shards->Rebalance(*ctx.client, dry_run));
  for (const client::ShardFanout::Move& m : moves) {
    if (ctx.json) {
      *ctx.out << nlohmann::json{{"agent_id", m.agent_id},
                                 {"from_shard", m.from_shard},
                                 {"events", m.events},
                                 {"archive_bytes", m.archive_bytes},
                                 {"moved", !dry_run}}
                      .dump()
               << '\n';
    } else {
      *ctx.out << (dry_run ? "would move " : "moved ") << m.agent_id << " from shard "
               << m.from_shard << " (" << m.events << " events"
               << (dry_run ? "" : absl::StrCat(", ", m.archive_bytes, " bytes")) << ")\n";
    }
  }
  if (!ctx.json) {
    *ctx.out << moves.size() << (dry_run ? " agents to move" : " agents moved")
             << "; every other agent is where the proxy routes it\n";
  }
  return absl::OkStatus();
}

absl::Status Checkpoint(const cli::Args& args, CommandContext& ctx) {
  if (!args.positional().empty()) return UsageError("unexpected argument");
  const std::optional<std::string> out = args.Get("out");
  if (!out) return UsageError("--out DIR is required");
  std::vector<v1::CheckpointResponse> written;
  if (ctx.shards != nullptr) {
    ASSIGN_OR_RETURN(written, ctx.shards->Checkpoint(*out));
  } else {
    ASSIGN_OR_RETURN(v1::CheckpointResponse done, ctx.client->Checkpoint(*out));
    written.push_back(std::move(done));
  }
  for (const v1::CheckpointResponse& done : written) {
    if (ctx.json) {
      *ctx.out << ToJsonLine(done) << '\n';
    } else {
      *ctx.out << "checkpoint written to " << done.out_dir() << " (" << done.bytes()
               << " bytes); start a server with --data-dir " << done.out_dir()
               << " to restore it\n";
    }
  }
  return absl::OkStatus();
}

absl::Status Health(const cli::Args& args, CommandContext& ctx) {
  if (!args.positional().empty()) return UsageError("unexpected argument");
  ASSIGN_OR_RETURN(bool serving, ctx.client->CheckHealth());
  if (ctx.json) {
    *ctx.out << nlohmann::json{{"status", serving ? "SERVING" : "NOT_SERVING"}}.dump() << '\n';
  } else {
    *ctx.out << (serving ? "SERVING" : "NOT_SERVING") << '\n';
  }
  if (!serving) return absl::UnavailableError("the server is not serving (it is shutting down)");
  return absl::OkStatus();
}

/// Bytes read from an archive file per ImportAgent message.
constexpr size_t kImportChunkBytes = 1u << 20;

absl::Status ExportAgent(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 1) return UsageError("expected exactly one AGENT");
  const std::optional<std::string> out = args.Get("out");
  if (!out) return UsageError("--out FILE is required");
  const std::string& agent = args.positional()[0];
  // Written beside the target and renamed at the end: a failed export leaves no partial file.
  const std::string partial = *out + ".partial";
  std::ofstream file(partial, std::ios::binary | std::ios::trunc);
  if (!file) return absl::InvalidArgumentError(absl::StrCat("--out: cannot write ", partial));
  uint64_t bytes = 0;
  absl::Status status = ctx.client->ExportAgent(agent, [&](const std::string& chunk) {
    file.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    bytes += chunk.size();
    return file ? absl::OkStatus()
                : absl::InternalError(absl::StrCat("writing ", partial, " failed"));
  });
  file.close();
  if (status.ok() && !file) status = absl::InternalError(absl::StrCat("writing ", partial));
  std::error_code ec;
  if (status.ok()) {
    std::filesystem::rename(partial, *out, ec);
    if (ec) status = absl::InternalError(absl::StrCat("renaming to ", *out, ": ", ec.message()));
  }
  if (!status.ok()) {
    std::filesystem::remove(partial, ec);
    return status;
  }
  if (ctx.json) {
    *ctx.out << nlohmann::json{{"agent_id", agent}, {"file", *out}, {"bytes", bytes}}.dump()
             << '\n';
  } else {
    *ctx.out << "exported agent " << agent << " to " << *out << " (" << bytes
             << " bytes); load it into a server with: ellactl admin import " << *out << '\n';
  }
  return absl::OkStatus();
}

absl::Status ImportAgent(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 1) return UsageError("expected exactly one FILE");
  const std::string& path = args.positional()[0];
  std::ifstream file(path, std::ios::binary);
  if (!file) return absl::NotFoundError(absl::StrCat("cannot read ", path));
  ASSIGN_OR_RETURN(
      v1::ImportAgentResponse imported,
      ctx.client->ImportAgent(args.Has("replace"), [&](std::string& chunk) -> absl::StatusOr<bool> {
        chunk.resize(kImportChunkBytes);
        file.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
        chunk.resize(static_cast<size_t>(file.gcount()));
        if (file.bad()) return absl::InternalError(absl::StrCat("reading ", path));
        return !chunk.empty();
      }));
  if (ctx.json) {
    *ctx.out << ToJsonLine(imported) << '\n';
  } else {
    *ctx.out << "imported agent " << imported.agent().agent_id() << " ("
             << imported.agent().event_count() << " events, " << imported.records() << " records, "
             << imported.bytes() << " bytes)\n";
  }
  return absl::OkStatus();
}

}  // namespace

std::vector<Command> AdminCommands() {
  return {
      {"admin tokens create", "--role agent|observer|admin [--agent ID]... [--name TEXT]",
       "create a bearer token (an agent token names its one agent; an observer token with no "
       "--agent reads every agent); with --shards, one that every shard accepts",
       cli::OptionSpec{{"role", "agent", "name"}, {}}, CreateToken},
      {"admin tokens list", "", "list tokens (never their secrets), of every shard with --shards",
       cli::OptionSpec{}, ListTokens},
      {"admin tokens revoke", "TOKEN_ID",
       "revoke a token: calls with it fail from now on (on every shard, with --shards)",
       cli::OptionSpec{}, RevokeToken},
      {"admin tokens sync", "--shards HOST:PORT,...",
       "copy every shard's revocations to the shards that lack them (a shard that was down "
       "during a revocation, or a new one)",
       cli::OptionSpec{}, SyncRevocations},
      {"admin rebalance", "--shards HOST:PORT,... --server PROXY [--dry-run]",
       "after adding a shard to the proxy: move each agent the proxy now routes elsewhere "
       "(export from its shard, import through the proxy, then delete the old copy)",
       cli::OptionSpec{{}, {"dry-run"}}, Rebalance},
      {"admin checkpoint", "--out DIR",
       "write a consistent copy of the database while serving (DIR on the server's machine; "
       "with --shards, DIR/shard-I on each shard's)",
       cli::OptionSpec{{"out"}, {}}, Checkpoint},
      {"health", "",
       "the server's grpc.health.v1 status: SERVING (exit 0) or NOT_SERVING / unreachable "
       "(exit 1); needs no token",
       cli::OptionSpec{}, Health},
      {"admin export", "AGENT --out FILE",
       "write one agent's whole memory (events with vectors and images, knowledge, spatial map) "
       "to a portable archive FILE on this machine, from one snapshot",
       cli::OptionSpec{{"out"}, {}}, ExportAgent},
      {"admin import", "FILE [--replace]",
       "create the agent an archive holds, all or nothing (--replace: overwrite an agent of "
       "the same id)",
       cli::OptionSpec{{}, {"replace"}}, ImportAgent},
  };
}

}  // namespace ella::tools
