// ellactl admin tokens create|list|revoke, ellactl admin checkpoint
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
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
  ASSIGN_OR_RETURN(v1::CreateTokenResponse created, ctx.client->CreateToken(request));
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
  ASSIGN_OR_RETURN(std::vector<v1::AccessToken> tokens, ctx.client->ListTokens());
  if (ctx.json) {
    for (const v1::AccessToken& t : tokens) *ctx.out << ToJsonLine(t) << '\n';
    return absl::OkStatus();
  }
  Table table({"TOKEN_ID", "ROLE", "AGENTS", "NAME", "CREATED"});
  for (const v1::AccessToken& t : tokens) {
    std::string agents;
    for (const std::string& a : t.agent_ids())
      absl::StrAppend(&agents, agents.empty() ? "" : ",", a);
    if (agents.empty()) agents = t.role() == v1::ROLE_AGENT ? "-" : "(all)";
    table.AddRow({t.token_id(), RoleName(t.role()), agents, t.name(), FormatTime(t.created_at())});
  }
  table.Print(*ctx.out);
  return absl::OkStatus();
}

absl::Status RevokeToken(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 1) return UsageError("expected exactly one TOKEN_ID");
  RETURN_IF_ERROR(ctx.client->RevokeToken(args.positional()[0]));
  if (ctx.json) {
    *ctx.out << nlohmann::json{{"revoked", args.positional()[0]}}.dump() << '\n';
  } else {
    *ctx.out << "revoked " << args.positional()[0] << '\n';
  }
  return absl::OkStatus();
}

absl::Status Checkpoint(const cli::Args& args, CommandContext& ctx) {
  if (!args.positional().empty()) return UsageError("unexpected argument");
  const std::optional<std::string> out = args.Get("out");
  if (!out) return UsageError("--out DIR is required");
  ASSIGN_OR_RETURN(v1::CheckpointResponse done, ctx.client->Checkpoint(*out));
  if (ctx.json) {
    *ctx.out << ToJsonLine(done) << '\n';
  } else {
    *ctx.out << "checkpoint written to " << done.out_dir() << " (" << done.bytes()
             << " bytes); start a server with --data-dir " << done.out_dir() << " to restore it\n";
  }
  return absl::OkStatus();
}

}  // namespace

std::vector<Command> AdminCommands() {
  return {
      {"admin tokens create", "--role agent|observer|admin [--agent ID]... [--name TEXT]",
       "create a bearer token (an agent token names its one agent; an observer token with no "
       "--agent reads every agent)",
       cli::OptionSpec{{"role", "agent", "name"}, {}}, CreateToken},
      {"admin tokens list", "", "list tokens (never their secrets)", cli::OptionSpec{}, ListTokens},
      {"admin tokens revoke", "TOKEN_ID", "revoke a token: calls with it fail from now on",
       cli::OptionSpec{}, RevokeToken},
      {"admin checkpoint", "--out DIR",
       "write a consistent copy of the database while serving (DIR on the server's machine)",
       cli::OptionSpec{{"out"}, {}}, Checkpoint},
  };
}

}  // namespace ella::tools
