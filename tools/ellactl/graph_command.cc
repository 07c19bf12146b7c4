// ellactl graph: an agent's semantic graph as Graphviz DOT (and PNG when `dot` is installed).
#include <google/protobuf/util/time_util.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "absl/strings/str_cat.h"
#include "commands.h"
#include "ella/base/status_macros.h"
#include "graph_dot.h"
#include "values.h"

namespace ella::tools {
namespace {

namespace v1 = ::ella::memory::v1;
using google::protobuf::util::TimeUtil;

constexpr uint64_t kDefaultMaxNodes = 2000;

bool ValidAt(const v1::KnowledgeItem& item, const google::protobuf::Timestamp& at) {
  if (item.valid_from() > at) return false;
  return !item.has_valid_to() || item.valid_to() > at;
}

absl::Status Graph(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 1) return UsageError("expected one AGENT_ID");
  const std::optional<std::string> out = args.Get("out");
  if (!out) return UsageError("--out FILE.dot is required");
  google::protobuf::Timestamp at = TimeUtil::GetCurrentTime();
  if (std::optional<std::string> text = args.Get("at")) {
    absl::StatusOr<google::protobuf::Timestamp> t = ParseTime(*text, "at");
    if (!t.ok()) return UsageError(t.status().message());
    at = *t;
  }
  uint64_t max_nodes = kDefaultMaxNodes;
  if (std::optional<std::string> n = args.Get("max-nodes")) {
    absl::StatusOr<uint64_t> v = ParseUint(*n, "max-nodes");
    if (!v.ok() || *v == 0) return UsageError("--max-nodes: a positive integer");
    max_nodes = *v;
  }
  const std::string& agent_id = args.positional()[0];
  std::vector<v1::Node> nodes;
  v1::ListNodesRequest list;
  list.set_agent_id(agent_id);
  list.set_page_size(500);
  do {
    ASSIGN_OR_RETURN(v1::ListNodesResponse page, ctx.client->ListNodes(list));
    for (const v1::Node& n : page.nodes()) {
      if (nodes.size() < max_nodes) nodes.push_back(n);
    }
    list.set_page_token(nodes.size() < max_nodes ? page.next_page_token() : "");
  } while (!list.page_token().empty());
  std::vector<v1::KnowledgeItem> items;
  std::set<uint64_t> seen;
  for (const v1::Node& n : nodes) {
    v1::GetNodeRequest get;
    get.set_agent_id(agent_id);
    get.set_name(n.name());
    get.set_include_items(true);
    ASSIGN_OR_RETURN(v1::GetNodeResponse got, ctx.client->GetNode(get));
    for (const v1::KnowledgeItem& i : got.items()) {
      if ((args.Has("any-time") || ValidAt(i, at)) && seen.insert(i.item_id()).second) {
        items.push_back(i);
      }
    }
  }
  std::ofstream file(*out);
  file << GraphToDot(nodes, items);
  if (!file.good()) return absl::UnavailableError(absl::StrCat(*out, ": cannot write"));
  file.close();
  nlohmann::json report{{"dot", *out}, {"nodes", nodes.size()}, {"items", items.size()}};
  if (!ctx.json) {
    *ctx.out << "wrote " << *out << " (" << nodes.size() << " nodes, " << items.size()
             << " items)\n";
  }
  if (std::optional<std::string> png = args.Get("png")) {
    if (std::system("command -v dot >/dev/null 2>&1") != 0) {
      constexpr char kNoDot[] = "Graphviz `dot` is not installed (apt-get install graphviz)";
      report["pngSkipped"] = kNoDot;
      if (!ctx.json) *ctx.out << "no PNG: " << kNoDot << "\n";
    } else {
      const std::string command =
          absl::StrCat("dot -Tpng ", DotQuote(*out), " -o ", DotQuote(*png));
      if (std::system(command.c_str()) != 0) {
        return absl::InternalError(absl::StrCat("`", command, "` failed"));
      }
      report["png"] = *png;
      if (!ctx.json) *ctx.out << "wrote " << *png << '\n';
    }
  }
  if (ctx.json) *ctx.out << report.dump() << '\n';
  return absl::OkStatus();
}

}  // namespace

std::vector<Command> GraphCommands() {
  return {{"graph",
           "AGENT_ID --out FILE.dot [--png FILE.png] [--at T] [--any-time] [--max-nodes N]",
           "write the agent's semantic graph as Graphviz DOT (items valid at --at, default now)",
           cli::OptionSpec{{"out", "png", "at", "max-nodes"}, {"any-time"}}, Graph}};
}

}  // namespace ella::tools
