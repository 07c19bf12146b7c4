// ellactl events add|get|list|delete
#include <iostream>

#include "absl/strings/str_cat.h"
#include "commands.h"
#include "ella/base/status_macros.h"
#include "event_input.h"
#include "output.h"
#include "values.h"

namespace ella::tools {
namespace {

namespace v1 = ::ella::memory::v1;

constexpr size_t kDefaultBatchSize = 500;  ///< events per AddEvents call, under the server limit
constexpr size_t kDescriptionColumnChars = 60;

absl::Status Add(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 1) return UsageError("expected one AGENT_ID");
  const std::string& agent_id = args.positional()[0];
  std::vector<v1::Event> events;
  if (std::optional<std::string> file = args.Get("file")) {
    absl::StatusOr<std::vector<v1::Event>> parsed = EventsFromJsonLines(*file);
    if (!parsed.ok()) return UsageError(parsed.status().message());
    events = *std::move(parsed);
    if (events.empty()) return UsageError(absl::StrCat(*file, ": no events"));
  } else {
    absl::StatusOr<v1::Event> event = EventFromArgs(args);
    if (!event.ok()) return UsageError(event.status().message());
    events.push_back(*std::move(event));
  }
  size_t batch_size = kDefaultBatchSize;
  if (std::optional<std::string> text = args.Get("batch-size")) {
    absl::StatusOr<uint64_t> n = ParseUint(*text, "batch-size");
    if (!n.ok() || *n == 0) return UsageError("--batch-size: must be a positive integer");
    batch_size = *n;
  }
  // Each batch is atomic on the server; the whole file was parsed first so that a typo on the
  // last line does not leave half a file stored.
  std::vector<uint64_t> ids;
  for (size_t start = 0; start < events.size(); start += batch_size) {
    const size_t end = std::min(events.size(), start + batch_size);
    std::vector<v1::Event> batch(events.begin() + static_cast<ptrdiff_t>(start),
                                 events.begin() + static_cast<ptrdiff_t>(end));
    absl::StatusOr<std::vector<uint64_t>> added = ctx.client->AddEvents(agent_id, std::move(batch));
    if (!added.ok()) {
      if (!ids.empty()) {  // on stderr: --json output stays JSON
        std::cerr << "stored " << ids.size() << " events before the failure (ids " << ids.front()
                  << ".." << ids.back() << ")\n";
      }
      return absl::Status(added.status().code(),
                          absl::StrCat("events ", start, "..", end - 1,
                                       " of the input: ", added.status().message()));
    }
    ids.insert(ids.end(), added->begin(), added->end());
  }
  if (ctx.json) {
    v1::AddEventsResponse response;
    response.mutable_event_ids()->Add(ids.begin(), ids.end());
    *ctx.out << ToJsonLine(response) << '\n';
  } else if (ids.size() == 1) {
    *ctx.out << "added event " << ids[0] << '\n';
  } else {
    *ctx.out << "added " << ids.size() << " events (ids " << ids.front() << ".." << ids.back()
             << ")\n";
  }
  return absl::OkStatus();
}

absl::Status GetEvent(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 2) return UsageError("expected AGENT_ID EVENT_ID");
  absl::StatusOr<uint64_t> id = ParseUint(args.positional()[1], "EVENT_ID");
  if (!id.ok()) return UsageError(id.status().message());
  ASSIGN_OR_RETURN(v1::Event event, ctx.client->GetEvent(args.positional()[0], *id));
  if (ctx.json) {
    PrintEvents({event}, ctx);
    return absl::OkStatus();
  }
  std::ostream& out = *ctx.out;
  out << "event_id:          " << event.event_id() << '\n'
      << "created_at:        " << FormatTime(event.created_at()) << '\n'
      << "last_accessed_at:  " << FormatTime(event.last_accessed_at()) << '\n'
      << "location:          " << (event.has_location() ? FormatLocation(event.location()) : "-")
      << '\n'
      << "place:             " << event.place() << '\n'
      << "kind:              " << event.kind() << '\n'
      << "description:       " << event.description() << '\n'
      << "image:             " << event.image().size() << " bytes\n"
      << "text_embedding:    " << event.text_embedding_size() << " values\n"
      << "image_embedding:   " << event.image_embedding_size() << " values\n";
  std::string names;
  for (const std::string& name : event.names()) names += (names.empty() ? "" : ", ") + name;
  out << "names:             " << names << '\n';
  for (const auto& [k, v] : event.attributes()) out << "  " << k << ": " << v << '\n';
  return absl::OkStatus();
}

absl::Status ListEvents(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 1) return UsageError("expected AGENT_ID");
  v1::ListEventsRequest request;
  request.set_agent_id(args.positional()[0]);
  if (std::optional<std::string> t = args.Get("after")) {
    absl::StatusOr<google::protobuf::Timestamp> ts = ParseTime(*t, "after");
    if (!ts.ok()) return UsageError(ts.status().message());
    *request.mutable_created_after() = *ts;
  }
  if (std::optional<std::string> t = args.Get("before")) {
    absl::StatusOr<google::protobuf::Timestamp> ts = ParseTime(*t, "before");
    if (!ts.ok()) return UsageError(ts.status().message());
    *request.mutable_created_before() = *ts;
  }
  if (std::optional<std::string> n = args.Get("limit")) {
    absl::StatusOr<uint64_t> limit = ParseUint(*n, "limit");
    if (!limit.ok() || *limit > UINT32_MAX) return UsageError("--limit: bad value");
    request.set_limit(static_cast<uint32_t>(*limit));
  }
  if (ctx.json) {  // stream straight through: memories can be large
    return ctx.client->ListEvents(request, [&](const v1::Event& event) {
      PrintEvents({event}, ctx);
      return true;
    });
  }
  ASSIGN_OR_RETURN(std::vector<v1::Event> events, ctx.client->ListEvents(request));
  PrintEvents(events, ctx);
  return absl::OkStatus();
}

absl::Status DeleteEvents(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() < 2) return UsageError("expected AGENT_ID EVENT_ID...");
  std::vector<uint64_t> ids;
  for (size_t i = 1; i < args.positional().size(); ++i) {
    absl::StatusOr<uint64_t> id = ParseUint(args.positional()[i], "EVENT_ID");
    if (!id.ok()) return UsageError(id.status().message());
    ids.push_back(*id);
  }
  ASSIGN_OR_RETURN(uint64_t deleted, ctx.client->DeleteEvents(args.positional()[0], ids));
  if (ctx.json) {
    v1::DeleteEventsResponse response;
    response.set_deleted(deleted);
    *ctx.out << ToJsonLine(response) << '\n';
  } else {
    *ctx.out << "deleted " << deleted << (deleted == 1 ? " event\n" : " events\n");
  }
  return absl::OkStatus();
}

}  // namespace

void PrintEvents(const std::vector<v1::Event>& events, CommandContext& ctx) {
  if (ctx.json) {
    for (v1::Event event : events) {
      if (!ctx.vectors) {
        event.clear_image();
        event.clear_text_embedding();
        event.clear_image_embedding();
      }
      *ctx.out << ToJsonLine(event) << '\n';
    }
    return;
  }
  Table table({"ID", "CREATED", "LAST_ACCESSED", "PLACE", "KIND", "LOCATION", "DESCRIPTION"});
  for (const v1::Event& e : events) {
    table.AddRow({std::to_string(e.event_id()), FormatTime(e.created_at()),
                  FormatTime(e.last_accessed_at()), e.place(), e.kind(),
                  e.has_location() ? FormatLocation(e.location()) : "-",
                  Truncate(e.description(), kDescriptionColumnChars)});
  }
  table.Print(*ctx.out);
}

std::vector<Command> EventCommands() {
  return {
      {"events add",
       "AGENT_ID (--time T [--location X,Y,Z] [--place P] [--description TEXT] [--image FILE] "
       "[--kind K] [--name N]... [--attr KEY=VALUE]... | --file EVENTS.jsonl [--batch-size N])",
       "add one event from flags, or many from a JSON-lines file",
       {{"time", "location", "place", "description", "image", "kind", "name", "attr", "file",
         "batch-size"},
        {}},
       Add},
      {"events get", "AGENT_ID EVENT_ID", "show one event", {}, GetEvent},
      {"events list",
       "AGENT_ID [--after T] [--before T] [--limit N]",
       "list events in creation order (created_after <= created_at < created_before)",
       {{"after", "before", "limit"}, {}},
       ListEvents},
      {"events delete", "AGENT_ID EVENT_ID...", "delete events", {}, DeleteEvents},
  };
}

}  // namespace ella::tools
