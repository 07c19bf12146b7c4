// ellactl knowledge import|node|predicate|add|get|list|query|multihop|neighbors|history|
// delete-node, and ellactl context.

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "commands.h"
#include "ella/base/status_macros.h"
#include "knowledge_input.h"
#include "output.h"
#include "values.h"

namespace ella::tools {
namespace {

namespace v1 = ::ella::memory::v1;

constexpr size_t kTextColumnChars = 60;

absl::StatusOr<google::protobuf::Timestamp> RequiredTime(const cli::Args& args, const char* option,
                                                         const char* why) {
  const std::optional<std::string> text = args.Get(option);
  if (!text) return UsageError(absl::StrCat("--", option, " is required: ", why));
  absl::StatusOr<google::protobuf::Timestamp> t = ParseTime(*text, option);
  if (!t.ok()) return UsageError(t.status().message());
  return t;
}

absl::StatusOr<uint32_t> TopK(const cli::Args& args) {
  std::optional<std::string> k = args.Get("k");
  if (!k) return kDefaultTopK;
  absl::StatusOr<uint64_t> n = ParseUint(*k, "k");
  if (!n.ok() || *n > UINT32_MAX) return UsageError("-k: bad value");
  return static_cast<uint32_t>(*n);
}

/// --at, --known-at, --any-time, --predicate, --type into a filter.
absl::Status FillFilter(const cli::Args& args, v1::KnowledgeFilter& filter) {
  if (std::optional<std::string> at = args.Get("at")) {
    absl::StatusOr<google::protobuf::Timestamp> t = ParseTime(*at, "at");
    if (!t.ok()) return UsageError(t.status().message());
    *filter.mutable_valid_at() = *t;
  }
  if (std::optional<std::string> at = args.Get("known-at")) {
    absl::StatusOr<google::protobuf::Timestamp> t = ParseTime(*at, "known-at");
    if (!t.ok()) return UsageError(t.status().message());
    *filter.mutable_known_at() = *t;
  }
  filter.set_any_validity(args.Has("any-time"));
  for (const std::string& p : args.GetAll("predicate")) filter.add_predicates(p);
  for (const std::string& t : args.GetAll("type")) filter.add_node_types(t);
  return absl::OkStatus();
}

std::string ObjectOf(const v1::KnowledgeItem& item) {
  return item.object().empty() ? absl::StrCat("\"", item.object_literal(), "\"") : item.object();
}

std::string Validity(const v1::KnowledgeItem& item) {
  return absl::StrCat(FormatTime(item.valid_from()), " .. ",
                      item.has_valid_to() ? FormatTime(item.valid_to()) : "");
}

void PrintItems(const google::protobuf::RepeatedPtrField<v1::KnowledgeItem>& items,
                CommandContext& ctx) {
  if (ctx.json) {
    for (const v1::KnowledgeItem& i : items) *ctx.out << ToJsonLine(i) << '\n';
    return;
  }
  Table table({"ITEM", "SUBJECT", "PREDICATE", "OBJECT", "VALID", "TEXT"});
  for (const v1::KnowledgeItem& i : items) {
    table.AddRow({std::to_string(i.item_id()), i.subject(), i.predicate(), ObjectOf(i), Validity(i),
                  Truncate(i.text(), kTextColumnChars)});
  }
  table.Print(*ctx.out);
}

void PrintScored(const google::protobuf::RepeatedPtrField<v1::ScoredKnowledge>& results,
                 bool multi_hop, CommandContext& ctx) {
  if (ctx.json) {
    for (const v1::ScoredKnowledge& s : results) *ctx.out << ToJsonLine(s) << '\n';
    return;
  }
  std::vector<std::string> headers = {"RANK", "SCORE", "SIMILARITY"};
  if (multi_hop) headers.insert(headers.end(), {"KEYWORDS", "GRAPH"});
  headers.insert(headers.end(), {"ITEM", "SUBJECT", "PREDICATE", "OBJECT", "TEXT"});
  Table table(headers);
  int rank = 0;
  for (const v1::ScoredKnowledge& s : results) {
    std::vector<std::string> row = {std::to_string(++rank), absl::StrFormat("%.4f", s.score()),
                                    absl::StrFormat("%.4f", s.similarity())};
    if (multi_hop) {
      row.push_back(absl::StrFormat("%.2f", s.keywords()));
      row.push_back(absl::StrFormat("%.4f", s.graph()));
    }
    row.insert(row.end(),
               {std::to_string(s.item().item_id()), s.item().subject(), s.item().predicate(),
                ObjectOf(s.item()), Truncate(s.item().text(), kTextColumnChars)});
    table.AddRow(std::move(row));
  }
  table.Print(*ctx.out);
}

absl::Status Import(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 1) return UsageError("expected one AGENT_ID");
  const std::optional<std::string> file = args.Get("file");
  if (!file) return UsageError("--file SEED.json is required");
  absl::StatusOr<std::string> seed = ReadFile(*file);
  if (!seed.ok()) return UsageError(seed.status().message());
  ASSIGN_OR_RETURN(google::protobuf::Timestamp time,
                   RequiredTime(args, "time", "when the agent learned this knowledge"));
  v1::ImportSeedKnowledgeRequest request;
  request.set_agent_id(args.positional()[0]);
  request.set_json(*std::move(seed));
  *request.mutable_time() = time;
  ASSIGN_OR_RETURN(v1::ImportSeedKnowledgeResponse done, ctx.client->ImportSeedKnowledge(request));
  if (ctx.json) {
    *ctx.out << ToJsonLine(done) << '\n';
  } else {
    *ctx.out << "imported " << done.nodes() << " nodes and " << done.items() << " items";
    if (done.unchanged_items() > 0) {
      *ctx.out << " (" << done.unchanged_items() << " items already known)";
    }
    *ctx.out << '\n';
  }
  return absl::OkStatus();
}

absl::Status UpsertNode(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 2) return UsageError("expected AGENT_ID NAME");
  v1::UpsertNodesRequest request;
  request.set_agent_id(args.positional()[0]);
  v1::Node* node = request.add_nodes();
  node->set_name(args.positional()[1]);
  node->set_type(args.Get("type").value_or(""));
  node->set_description(args.Get("description").value_or(""));
  absl::StatusOr<std::map<std::string, std::string>> attrs =
      ParsePairs(args.GetAll("attr"), "attr");
  if (!attrs.ok()) return UsageError(attrs.status().message());
  node->mutable_attributes()->insert(attrs->begin(), attrs->end());
  if (std::optional<std::string> loc = args.Get("location")) {
    absl::StatusOr<v1::Vec3> v = ParseLocation(*loc, "location");
    if (!v.ok()) return UsageError(v.status().message());
    *node->mutable_location() = *v;
  }
  if (std::optional<std::string> seen = args.Get("seen")) {
    absl::StatusOr<google::protobuf::Timestamp> t = ParseTime(*seen, "seen");
    if (!t.ok()) return UsageError(t.status().message());
    *node->mutable_first_seen() = *t;
    *node->mutable_last_seen() = *t;
  }
  ASSIGN_OR_RETURN(v1::UpsertNodesResponse done, ctx.client->UpsertNodes(request));
  if (ctx.json) {
    *ctx.out << ToJsonLine(done.nodes(0)) << '\n';
  } else {
    *ctx.out << (done.created() ? "created " : "updated ") << done.nodes(0).type() << " node \""
             << done.nodes(0).name() << "\"\n";
  }
  return absl::OkStatus();
}

absl::Status Predicate(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 2) return UsageError("expected AGENT_ID PREDICATE");
  v1::DeclarePredicatesRequest request;
  request.set_agent_id(args.positional()[0]);
  v1::Predicate* p = request.add_predicates();
  p->set_name(args.positional()[1]);
  p->set_functional(args.Has("functional"));
  ASSIGN_OR_RETURN(v1::DeclarePredicatesResponse done, ctx.client->DeclarePredicates(request));
  if (ctx.json) {
    for (const v1::Predicate& d : done.predicates()) *ctx.out << ToJsonLine(d) << '\n';
    return absl::OkStatus();
  }
  Table table({"PREDICATE", "FUNCTIONAL"});
  for (const v1::Predicate& d : done.predicates()) {
    table.AddRow({d.name(), d.functional() ? "yes" : "no"});
  }
  table.Print(*ctx.out);
  return absl::OkStatus();
}

absl::Status AddItems(const cli::Args& args, CommandContext& ctx) {
  v1::AddKnowledgeRequest request;
  request.set_create_missing_nodes(args.Has("create-nodes"));
  if (std::optional<std::string> file = args.Get("file")) {
    if (args.positional().size() != 1) return UsageError("expected AGENT_ID with --file");
    std::optional<google::protobuf::Timestamp> default_time;
    if (std::optional<std::string> t = args.Get("time")) {
      absl::StatusOr<google::protobuf::Timestamp> parsed = ParseTime(*t, "time");
      if (!parsed.ok()) return UsageError(parsed.status().message());
      default_time = *parsed;
    }
    absl::StatusOr<std::vector<v1::KnowledgeItem>> items =
        KnowledgeFromJsonLines(*file, default_time);
    if (!items.ok()) return UsageError(items.status().message());
    for (v1::KnowledgeItem& i : *items) *request.add_items() = std::move(i);
  } else {
    if (args.positional().size() != 4) {
      return UsageError("expected AGENT_ID SUBJECT PREDICATE OBJECT (or --file)");
    }
    v1::KnowledgeItem* item = request.add_items();
    item->set_subject(args.positional()[1]);
    item->set_predicate(args.positional()[2]);
    if (args.Has("literal")) {
      item->set_object_literal(args.positional()[3]);
    } else {
      item->set_object(args.positional()[3]);
    }
    item->set_text(args.Get("text").value_or(""));
    ASSIGN_OR_RETURN(google::protobuf::Timestamp time,
                     RequiredTime(args, "time", "when it became true (valid_from)"));
    *item->mutable_valid_from() = time;
    if (std::optional<std::string> to = args.Get("valid-to")) {
      absl::StatusOr<google::protobuf::Timestamp> t = ParseTime(*to, "valid-to");
      if (!t.ok()) return UsageError(t.status().message());
      *item->mutable_valid_to() = *t;
    }
    const std::string source = args.Get("source").value_or("observation");
    if (source == "seed") {
      item->set_source(v1::KNOWLEDGE_SOURCE_SEED);
    } else if (source == "observation") {
      item->set_source(v1::KNOWLEDGE_SOURCE_OBSERVATION);
    } else if (source == "conversation") {
      item->set_source(v1::KNOWLEDGE_SOURCE_CONVERSATION);
    } else {
      return UsageError("--source must be seed, observation or conversation");
    }
    if (std::optional<std::string> c = args.Get("confidence")) {
      absl::StatusOr<double> v = ParseDouble(*c, "confidence");
      if (!v.ok()) return UsageError(v.status().message());
      item->set_confidence(static_cast<float>(*v));
    }
  }
  request.set_agent_id(args.positional()[0]);
  ASSIGN_OR_RETURN(v1::AddKnowledgeResponse done, ctx.client->AddKnowledge(request));
  if (ctx.json) {
    *ctx.out << ToJsonLine(done) << '\n';
    return absl::OkStatus();
  }
  *ctx.out << "added " << done.item_ids_size() - static_cast<int>(done.unchanged_items())
           << " items";
  if (done.unchanged_items() > 0) {
    *ctx.out << ", " << done.unchanged_items() << " already known";
  }
  if (done.closed_item_ids_size() > 0) {
    *ctx.out << ", closed " << done.closed_item_ids_size() << " older values";
  }
  if (done.created_nodes() > 0) *ctx.out << ", created " << done.created_nodes() << " nodes";
  *ctx.out << '\n';
  return absl::OkStatus();
}

absl::Status GetNode(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 2) return UsageError("expected AGENT_ID NAME");
  v1::GetNodeRequest request;
  request.set_agent_id(args.positional()[0]);
  request.set_name(args.positional()[1]);
  request.set_include_items(true);
  uint64_t events = 20;
  if (std::optional<std::string> n = args.Get("events")) {
    absl::StatusOr<uint64_t> v = ParseUint(*n, "events");
    if (!v.ok() || *v > UINT32_MAX) return UsageError("--events: bad value");
    events = *v;
  }
  request.set_max_event_ids(static_cast<uint32_t>(events));
  ASSIGN_OR_RETURN(v1::GetNodeResponse got, ctx.client->GetNode(request));
  if (ctx.json) {
    *ctx.out << ToJsonLine(got) << '\n';
    return absl::OkStatus();
  }
  const v1::Node& n = got.node();
  *ctx.out << n.name() << " (" << n.type() << ", key \"" << n.key() << "\")\n";
  if (!n.description().empty()) *ctx.out << "  " << n.description() << '\n';
  for (const auto& [k, v] : n.attributes()) *ctx.out << "  " << k << ": " << v << '\n';
  if (n.has_location()) *ctx.out << "  location: " << FormatLocation(n.location()) << '\n';
  if (n.has_first_seen()) {
    *ctx.out << "  seen: " << FormatTime(n.first_seen()) << " .. " << FormatTime(n.last_seen())
             << '\n';
  }
  std::string ids;
  for (uint64_t id : got.event_ids()) absl::StrAppend(&ids, ids.empty() ? "" : ",", id);
  *ctx.out << "  events naming it (newest first): " << (ids.empty() ? "none" : ids) << "\n\n";
  PrintItems(got.items(), ctx);
  return absl::OkStatus();
}

absl::Status ListNodes(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 1) return UsageError("expected one AGENT_ID");
  v1::ListNodesRequest request;
  request.set_agent_id(args.positional()[0]);
  for (const std::string& t : args.GetAll("type")) request.add_types(t);
  request.set_page_size(500);
  Table table({"NAME", "TYPE", "ITEMS", "LOCATION", "DESCRIPTION"});
  do {
    ASSIGN_OR_RETURN(v1::ListNodesResponse page, ctx.client->ListNodes(request));
    for (const v1::Node& n : page.nodes()) {
      if (ctx.json) {
        *ctx.out << ToJsonLine(n) << '\n';
      } else {
        table.AddRow({n.name(), n.type(), std::to_string(n.item_count()),
                      n.has_location() ? FormatLocation(n.location()) : "",
                      Truncate(n.description(), kTextColumnChars)});
      }
    }
    request.set_page_token(page.next_page_token());
  } while (!request.page_token().empty());
  if (!ctx.json) table.Print(*ctx.out);
  return absl::OkStatus();
}

absl::Status Query(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 2) return UsageError("expected AGENT_ID TEXT");
  v1::QueryKnowledgeRequest request;
  request.set_agent_id(args.positional()[0]);
  request.set_text(args.positional()[1]);
  ASSIGN_OR_RETURN(uint32_t k, TopK(args));
  request.set_top_k(k);
  RETURN_IF_ERROR(FillFilter(args, *request.mutable_filter()));
  ASSIGN_OR_RETURN(v1::QueryKnowledgeResponse r, ctx.client->QueryKnowledge(request));
  PrintScored(r.results(), false, ctx);
  if (!ctx.json) {
    *ctx.out << r.candidates() << " candidates, " << r.elapsed_us() << " us on the server\n";
  }
  return absl::OkStatus();
}

absl::Status MultiHop(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 2) return UsageError("expected AGENT_ID TEXT");
  v1::MultiHopRequest request;
  request.set_agent_id(args.positional()[0]);
  request.set_text(args.positional()[1]);
  for (const std::string& s : args.GetAll("seed")) request.add_seeds(s);
  ASSIGN_OR_RETURN(uint32_t k, TopK(args));
  request.set_top_k(k);
  RETURN_IF_ERROR(FillFilter(args, *request.mutable_filter()));
  ASSIGN_OR_RETURN(v1::MultiHopResponse r, ctx.client->MultiHop(request));
  if (ctx.json) {
    *ctx.out << ToJsonLine(r) << '\n';
    return absl::OkStatus();
  }
  std::string seeds;
  for (const std::string& s : r.seeds()) absl::StrAppend(&seeds, seeds.empty() ? "" : ", ", s);
  *ctx.out << "seeds: " << (seeds.empty() ? "(none)" : seeds) << '\n';
  PrintScored(r.results(), true, ctx);
  std::string reached;
  for (const v1::ScoredNode& n : r.nodes()) {
    absl::StrAppend(&reached, reached.empty() ? "" : ", ", n.node().name(),
                    absl::StrFormat(" (%.3f)", n.graph()));
  }
  *ctx.out << "reached: " << (reached.empty() ? "(none)" : reached) << '\n'
           << r.candidates() << " candidates, " << r.elapsed_us() << " us on the server\n";
  return absl::OkStatus();
}

absl::Status Neighbors(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 2) return UsageError("expected AGENT_ID NAME");
  v1::NeighborsRequest request;
  request.set_agent_id(args.positional()[0]);
  request.set_name(args.positional()[1]);
  if (std::optional<std::string> h = args.Get("hops")) {
    absl::StatusOr<uint64_t> v = ParseUint(*h, "hops");
    if (!v.ok() || *v == 0 || *v > UINT32_MAX) return UsageError("--hops: a positive integer");
    request.set_hops(static_cast<uint32_t>(*v));
  }
  RETURN_IF_ERROR(FillFilter(args, *request.mutable_filter()));
  ASSIGN_OR_RETURN(v1::NeighborsResponse r, ctx.client->Neighbors(request));
  if (ctx.json) {
    *ctx.out << ToJsonLine(r) << '\n';
    return absl::OkStatus();
  }
  Table nodes({"HOPS", "NAME", "TYPE", "ITEMS"});
  for (const v1::NodeAtDistance& n : r.nodes()) {
    nodes.AddRow({std::to_string(n.distance()), n.node().name(), n.node().type(),
                  std::to_string(n.node().item_count())});
  }
  nodes.Print(*ctx.out);
  if (r.truncated()) *ctx.out << "(truncated at the node limit)\n";
  *ctx.out << '\n';
  PrintItems(r.items(), ctx);
  return absl::OkStatus();
}

absl::Status History(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 3) return UsageError("expected AGENT_ID SUBJECT PREDICATE");
  v1::HistoryRequest request;
  request.set_agent_id(args.positional()[0]);
  request.set_subject(args.positional()[1]);
  request.set_predicate(args.positional()[2]);
  ASSIGN_OR_RETURN(v1::HistoryResponse r, ctx.client->History(request));
  PrintItems(r.items(), ctx);
  return absl::OkStatus();
}

absl::Status DeleteNode(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 2) return UsageError("expected AGENT_ID NAME");
  v1::DeleteNodeRequest request;
  request.set_agent_id(args.positional()[0]);
  request.set_name(args.positional()[1]);
  ASSIGN_OR_RETURN(v1::DeleteNodeResponse r, ctx.client->DeleteNode(request));
  if (ctx.json) {
    *ctx.out << ToJsonLine(r) << '\n';
  } else {
    *ctx.out << "deleted node \"" << request.name() << "\" and " << r.deleted_items() << " items\n";
  }
  return absl::OkStatus();
}

absl::Status Context(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 2) return UsageError("expected AGENT_ID TEXT");
  v1::ContextRequest request;
  request.set_agent_id(args.positional()[0]);
  request.set_text(args.positional()[1]);
  ASSIGN_OR_RETURN(google::protobuf::Timestamp time, RequiredTime(args, "time", "the query time"));
  *request.mutable_time() = time;
  if (std::optional<std::string> loc = args.Get("location")) {
    absl::StatusOr<v1::Vec3> v = ParseLocation(*loc, "location");
    if (!v.ok()) return UsageError(v.status().message());
    *request.mutable_location() = *v;
  }
  for (const auto& [option, setter] :
       {std::pair<const char*, void (v1::ContextRequest::*)(uint32_t)>{
            "events", &v1::ContextRequest::set_top_events},
        {"items", &v1::ContextRequest::set_top_items}}) {
    if (std::optional<std::string> n = args.Get(option)) {
      absl::StatusOr<uint64_t> v = ParseUint(*n, option);
      if (!v.ok() || *v > UINT32_MAX) return UsageError(absl::StrCat("--", option, ": bad value"));
      (request.*setter)(static_cast<uint32_t>(*v));
    }
  }
  request.set_read_only(args.Has("read-only"));
  ASSIGN_OR_RETURN(v1::ContextResponse r, ctx.client->Context(request));
  if (ctx.json) {
    *ctx.out << ToJsonLine(r) << '\n';
    return absl::OkStatus();
  }
  *ctx.out << "Experiences:\n";
  for (const v1::ScoredEvent& e : r.events()) {
    *ctx.out << absl::StrFormat("  %.3f  [%s] %s: %s\n", e.score(),
                                FormatTime(e.event().created_at()), e.event().place(),
                                e.event().description());
  }
  *ctx.out << "Knowledge:\n";
  for (const v1::ScoredKnowledge& s : r.items()) {
    *ctx.out << absl::StrFormat("  %.3f  %s\n", s.score(), s.item().text());
  }
  return absl::OkStatus();
}

const cli::OptionSpec kFilterOptions{{"at", "known-at", "predicate", "type", "k"}, {"any-time"}};

}  // namespace

std::vector<Command> KnowledgeCommands() {
  return {
      {"knowledge import", "AGENT_ID --file SEED.json --time T",
       "import an agent's seed knowledge (README \"Seed knowledge\")",
       cli::OptionSpec{{"file", "time"}, {}}, Import},
      {"knowledge node",
       "AGENT_ID NAME [--type T] [--description D] [--attr K=V]... "
       "[--location X,Y[,Z]] [--seen T]",
       "create or update a node (given fields replace, attributes merge)",
       cli::OptionSpec{{"type", "description", "attr", "location", "seen"}, {}}, UpsertNode},
      {"knowledge predicate", "AGENT_ID PREDICATE [--functional]",
       "declare a predicate functional (one value at a time) or not; lists all declared",
       cli::OptionSpec{{}, {"functional"}}, Predicate},
      {"knowledge add",
       "AGENT_ID SUBJECT PREDICATE OBJECT --time T [--literal] [--text S] [--valid-to T] "
       "[--source seed|observation|conversation] [--confidence C] [--create-nodes] | "
       "AGENT_ID --file ITEMS.jsonl [--time T] [--create-nodes]",
       "add knowledge items (a functional predicate closes the older value; a known fact is "
       "not added twice)",
       cli::OptionSpec{{"file", "time", "text", "valid-to", "source", "confidence"},
                       {"literal", "create-nodes"}},
       AddItems},
      {"knowledge get", "AGENT_ID NAME [--events N]",
       "a node with its items and the episodic events that name it",
       cli::OptionSpec{{"events"}, {}}, GetNode},
      {"knowledge list", "AGENT_ID [--type T]...", "every node, in key order",
       cli::OptionSpec{{"type"}, {}}, ListNodes},
      {"knowledge query",
       "AGENT_ID TEXT [-k N] [--at T] [--known-at T] [--any-time] "
       "[--predicate P]... [--type T]...",
       "the items most similar to TEXT (exact)", kFilterOptions, Query},
      {"knowledge multihop",
       "AGENT_ID TEXT [--seed NAME]... [-k N] [--at T] [--predicate P]... [--type T]...",
       "items ranked by similarity, keywords and a walk from the names in TEXT",
       cli::OptionSpec{{"seed", "at", "known-at", "predicate", "type", "k"}, {"any-time"}},
       MultiHop},
      {"knowledge neighbors", "AGENT_ID NAME [--hops N] [--at T] [--predicate P]...",
       "the nodes within N hops and the items between them",
       cli::OptionSpec{{"hops", "at", "known-at", "predicate", "type"}, {"any-time"}}, Neighbors},
      {"knowledge history", "AGENT_ID SUBJECT PREDICATE",
       "every value SUBJECT has had for PREDICATE, oldest first", cli::OptionSpec{}, History},
      {"knowledge delete-node", "AGENT_ID NAME", "delete a node and every item touching it",
       cli::OptionSpec{}, DeleteNode},
      {"context",
       "AGENT_ID TEXT --time T [--location X,Y[,Z]] [--events N] [--items N] "
       "[--read-only]",
       "what the agent would put in a prompt: top events and knowledge together",
       cli::OptionSpec{{"time", "location", "events", "items"}, {"read-only"}}, Context},
  };
}

}  // namespace ella::tools
