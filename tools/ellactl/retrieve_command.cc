// ellactl retrieve: the paper's spatiotemporal retrieval from a shell.
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "commands.h"
#include "ella/base/status_macros.h"
#include "output.h"
#include "values.h"

namespace ella::tools {
namespace {

namespace v1 = ::ella::memory::v1;

constexpr size_t kDescriptionColumnChars = 50;

absl::Status Retrieve(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() != 1) return UsageError("expected AGENT_ID");
  v1::RetrieveRequest request;
  request.set_agent_id(args.positional()[0]);
  const std::optional<std::string> time = args.Get("time");
  if (!time) return UsageError("--time is required: the query time t_q");
  absl::StatusOr<google::protobuf::Timestamp> t = ParseTime(*time, "time");
  if (!t.ok()) return UsageError(t.status().message());
  *request.mutable_time() = *t;
  if (std::optional<std::string> loc = args.Get("location")) {
    absl::StatusOr<v1::Vec3> v = ParseLocation(*loc, "location");
    if (!v.ok()) return UsageError(v.status().message());
    *request.mutable_location() = *v;
  }
  request.set_text(args.Get("text").value_or(""));
  if (std::optional<std::string> image = args.Get("image")) {
    absl::StatusOr<std::string> bytes = ReadFile(*image);
    if (!bytes.ok()) return UsageError(bytes.status().message());
    request.set_image(*std::move(bytes));
  }
  request.set_top_k(kDefaultTopK);
  if (std::optional<std::string> k = args.Get("k")) {
    absl::StatusOr<uint64_t> n = ParseUint(*k, "k");
    if (!n.ok() || *n > UINT32_MAX) return UsageError("-k: bad value");
    request.set_top_k(static_cast<uint32_t>(*n));
  }
  if (std::optional<std::string> w = args.Get("weights")) {
    const std::vector<std::string> parts = absl::StrSplit(*w, ',');
    double values[3];
    if (parts.size() != 3) return UsageError("--weights: expected PROXIMITY,RELEVANCE,RECENCY");
    for (size_t i = 0; i < 3; ++i) {
      absl::StatusOr<double> v = ParseDouble(parts[i], "weights");
      if (!v.ok()) return UsageError(v.status().message());
      values[i] = *v;
    }
    request.mutable_weights()->set_proximity(values[0]);
    request.mutable_weights()->set_relevance(values[1]);
    request.mutable_weights()->set_recency(values[2]);
  }
  for (const auto& [option, setter] :
       {std::pair<const char*, void (v1::RetrieveRequest::*)(double)>{
            "epsilon", &v1::RetrieveRequest::set_epsilon_m},
        {"decay", &v1::RetrieveRequest::set_recency_decay_per_hour}}) {
    if (std::optional<std::string> text = args.Get(option)) {
      absl::StatusOr<double> v = ParseDouble(*text, option);
      if (!v.ok()) return UsageError(v.status().message());
      (request.*setter)(*v);
    }
  }
  v1::RetrievalFilter* filter = request.mutable_filter();
  for (const std::string& p : args.GetAll("place")) filter->add_places(p);
  for (const std::string& k : args.GetAll("kind")) filter->add_kinds(k);
  for (const std::string& n : args.GetAll("name")) filter->add_names(n);
  // mutable_created_*() would set the field, so the bound is taken only when given.
  for (const auto& [option, field] :
       {std::pair{"after", &v1::RetrievalFilter::mutable_created_after},
        std::pair{"before", &v1::RetrievalFilter::mutable_created_before}}) {
    if (std::optional<std::string> text = args.Get(option)) {
      absl::StatusOr<google::protobuf::Timestamp> ts = ParseTime(*text, option);
      if (!ts.ok()) return UsageError(ts.status().message());
      *(filter->*field)() = *ts;
    }
  }
  request.set_read_only(args.Has("read-only"));
  if (std::optional<std::string> mode = args.Get("mode")) {
    if (*mode == "exact") {
      request.set_mode(v1::RETRIEVE_MODE_EXACT);
    } else if (*mode == "approximate") {
      request.set_mode(v1::RETRIEVE_MODE_APPROXIMATE);
    } else if (*mode == "reference") {
      request.set_mode(v1::RETRIEVE_MODE_REFERENCE);
    } else {
      return UsageError(
          absl::StrCat("--mode: exact, approximate or reference, not \"", *mode, "\""));
    }
  }

  ASSIGN_OR_RETURN(v1::RetrieveResponse response, ctx.client->Retrieve(request));
  if (ctx.json) {
    if (!ctx.vectors) {
      for (v1::ScoredEvent& s : *response.mutable_results()) {
        s.mutable_event()->clear_image();
        s.mutable_event()->clear_text_embedding();
        s.mutable_event()->clear_image_embedding();
      }
    }
    *ctx.out << ToJsonLine(response) << '\n';
    return absl::OkStatus();
  }
  Table table({"RANK", "ID", "SCORE", "PROXIMITY", "RELEVANCE", "RECENCY", "PLACE", "CREATED",
               "DESCRIPTION"});
  const v1::RetrieveStats& stats = response.stats();
  const auto component = [](bool used, double raw, double normalized) {
    return used ? absl::StrFormat("%.3f (%.2f)", raw, normalized) : std::string("-");
  };
  int rank = 0;
  for (const v1::ScoredEvent& s : response.results()) {
    table.AddRow({std::to_string(++rank), std::to_string(s.event().event_id()),
                  absl::StrFormat("%.4f", s.score()),
                  component(stats.proximity_used(), s.proximity(), s.proximity_normalized()),
                  component(stats.relevance_used(), s.relevance(), s.relevance_normalized()),
                  component(true, s.recency(), s.recency_normalized()), s.event().place(),
                  FormatTime(s.event().created_at()),
                  Truncate(s.event().description(), kDescriptionColumnChars)});
  }
  table.Print(*ctx.out);
  *ctx.out << stats.candidates() << " candidates, " << stats.rescored()
           << " re-scored from full vectors, " << stats.elapsed_us() << " us on the server"
           << (request.read_only() ? " (read-only)" : "") << "; raw (normalised) criteria\n";
  return absl::OkStatus();
}

}  // namespace

std::vector<Command> RetrieveCommands() {
  return {{"retrieve",
           "AGENT_ID --time T [--text TEXT] [--image FILE] [--location X,Y,Z] [-k N] "
           "[--place P]... [--kind K]... [--name N]... [--after T] [--before T] "
           "[--weights P,R,T] [--epsilon M] [--decay PER_HOUR] [--mode exact|approximate|"
           "reference] [--read-only]",
           "rank events by proximity, relevance and recency (the paper's formula)",
           {{"time", "text", "image", "location", "k", "weights", "epsilon", "decay", "place",
             "kind", "name", "after", "before", "mode"},
            {"read-only"}},
           Retrieve}};
}

}  // namespace ella::tools
