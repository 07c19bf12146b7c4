// ellactl agents create|list|get|delete
#include "absl/strings/str_cat.h"
#include "commands.h"
#include "ella/base/status_macros.h"
#include "output.h"
#include "values.h"

namespace ella::tools {
namespace {

namespace v1 = ::ella::memory::v1;

std::string ModelColumn(const std::string& model, uint32_t dim) {
  return absl::StrCat(model, " (", dim, ")");
}

void PrintAgents(const std::vector<v1::Agent>& agents, CommandContext& ctx) {
  if (ctx.json) {
    for (const v1::Agent& agent : agents) *ctx.out << ToJsonLine(agent) << '\n';
    return;
  }
  Table table(
      {"AGENT_ID", "DISPLAY_NAME", "EVENTS", "STORED_KB", "TEXT_MODEL", "IMAGE_MODEL", "CREATED"});
  for (const v1::Agent& a : agents) {
    // Episodic, semantic and spatial bytes together, as the byte quota counts them.
    const uint64_t stored = a.episodic_bytes() + a.semantic_bytes() + a.spatial_bytes();
    table.AddRow({a.agent_id(), a.display_name(), std::to_string(a.event_count()),
                  std::to_string((stored + 1023) / 1024), ModelColumn(a.text_model(), a.text_dim()),
                  ModelColumn(a.image_model(), a.image_dim()), FormatTime(a.created_at())});
  }
  table.Print(*ctx.out);
}

absl::Status RequireOnePositional(const cli::Args& args, absl::string_view what) {
  if (args.positional().size() != 1) {
    return UsageError(absl::StrCat("expected exactly one ", what));
  }
  return absl::OkStatus();
}

absl::Status Create(const cli::Args& args, CommandContext& ctx) {
  RETURN_IF_ERROR(RequireOnePositional(args, "AGENT_ID"));
  v1::CreateAgentRequest request;
  request.set_agent_id(args.positional()[0]);
  request.set_display_name(args.Get("display-name").value_or(""));
  absl::StatusOr<std::map<std::string, std::string>> profile =
      ParsePairs(args.GetAll("profile"), "profile");
  if (!profile.ok()) return UsageError(profile.status().message());
  request.mutable_profile()->insert(profile->begin(), profile->end());
  request.set_text_model(args.Get("text-model").value_or(""));
  request.set_image_model(args.Get("image-model").value_or(""));
  for (const auto& [option, setter] :
       {std::pair<const char*, void (v1::CreateAgentRequest::*)(uint32_t)>{
            "text-dim", &v1::CreateAgentRequest::set_text_dim},
        {"image-dim", &v1::CreateAgentRequest::set_image_dim}}) {
    if (std::optional<std::string> text = args.Get(option)) {
      absl::StatusOr<uint64_t> dim = ParseUint(*text, option);
      if (!dim.ok() || *dim > UINT32_MAX)
        return UsageError(absl::StrCat("--", option, ": bad value"));
      (request.*setter)(static_cast<uint32_t>(*dim));
    }
  }
  ASSIGN_OR_RETURN(v1::Agent agent, ctx.client->CreateAgent(request));
  PrintAgents({agent}, ctx);
  return absl::OkStatus();
}

absl::Status List(const cli::Args& args, CommandContext& ctx) {
  if (!args.positional().empty()) return UsageError("agents list takes no arguments");
  ASSIGN_OR_RETURN(std::vector<v1::Agent> agents,
                   ctx.shards != nullptr ? ctx.shards->ListAgents() : ctx.client->ListAgents());
  PrintAgents(agents, ctx);
  return absl::OkStatus();
}

absl::Status Get(const cli::Args& args, CommandContext& ctx) {
  RETURN_IF_ERROR(RequireOnePositional(args, "AGENT_ID"));
  ASSIGN_OR_RETURN(v1::Agent agent, ctx.client->GetAgent(args.positional()[0]));
  if (ctx.json) {
    *ctx.out << ToJsonLine(agent) << '\n';
    return absl::OkStatus();
  }
  PrintAgents({agent}, ctx);
  for (const auto& [key, value] : agent.profile()) *ctx.out << "  " << key << ": " << value << '\n';
  return absl::OkStatus();
}

absl::Status Delete(const cli::Args& args, CommandContext& ctx) {
  RETURN_IF_ERROR(RequireOnePositional(args, "AGENT_ID"));
  RETURN_IF_ERROR(ctx.client->DeleteAgent(args.positional()[0]));
  if (ctx.json) {
    *ctx.out << "{\"deleted\":true}\n";
  } else {
    *ctx.out << "deleted agent " << args.positional()[0] << " and all of its memory\n";
  }
  return absl::OkStatus();
}

}  // namespace

std::vector<Command> AgentCommands() {
  return {
      {"agents create",
       "AGENT_ID [--display-name NAME] [--profile KEY=VALUE]... [--text-model M --text-dim D] "
       "[--image-model M --image-dim D]",
       "create an agent (built-in embedders unless models are named)",
       {{"display-name", "profile", "text-model", "text-dim", "image-model", "image-dim"}, {}},
       Create},
      {"agents list", "", "list all agents (of every shard, with --shards)", {}, List},
      {"agents get", "AGENT_ID", "show one agent", {}, Get},
      {"agents delete", "AGENT_ID", "delete an agent and all of its memory", {}, Delete},
  };
}

}  // namespace ella::tools
