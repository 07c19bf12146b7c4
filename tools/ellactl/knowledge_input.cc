#include "knowledge_input.h"

#include <google/protobuf/util/json_util.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace ella::tools {
namespace {

using Json = nlohmann::json;
namespace v1 = ::ella::memory::v1;

/// Every accepted key and the proto3 JSON name it stands for.
const std::map<std::string, std::string>& KeyNames() {
  static const auto* names = new std::map<std::string, std::string>{
      {"subject", "subject"},
      {"predicate", "predicate"},
      {"object", "object"},
      {"value", "objectLiteral"},
      {"objectLiteral", "objectLiteral"},
      {"object_literal", "objectLiteral"},
      {"text", "text"},
      {"confidence", "confidence"},
      {"source", "source"},
      {"sourceEventId", "sourceEventId"},
      {"source_event_id", "sourceEventId"},
      {"learnedAt", "learnedAt"},
      {"learned_at", "learnedAt"},
      {"validFrom", "validFrom"},
      {"valid_from", "validFrom"},
      {"validTo", "validTo"},
      {"valid_to", "validTo"},
      {"textEmbedding", "textEmbedding"},
      {"text_embedding", "textEmbedding"},
  };
  return *names;
}

/// The line's object with every key under its proto3 JSON name; "seed" for a source is
/// KNOWLEDGE_SOURCE_SEED.
absl::StatusOr<Json> Canonical(const Json& line) {
  if (!line.is_object()) return absl::InvalidArgumentError("expected a JSON object");
  Json out = Json::object();
  for (const auto& [key, value] : line.items()) {
    auto name = KeyNames().find(key);
    if (name == KeyNames().end()) {
      std::vector<std::string> known;
      for (const auto& [k, v] : KeyNames()) known.push_back(k);
      return absl::InvalidArgumentError(
          absl::StrCat("unknown key \"", key, "\" (known: ", absl::StrJoin(known, ", "), ")"));
    }
    if (out.contains(name->second)) {
      return absl::InvalidArgumentError(absl::StrCat("\"", key, "\" repeats ", name->second,
                                                     " (e.g. both value and objectLiteral)"));
    }
    Json v = value;
    if (name->second == "source" && v.is_string()) {
      const std::string s = v.get<std::string>();
      if (s == "seed" || s == "observation" || s == "conversation") {
        v = absl::StrCat("KNOWLEDGE_SOURCE_", absl::AsciiStrToUpper(s));
      }
    }
    out[name->second] = std::move(v);
  }
  return out;
}

}  // namespace

absl::StatusOr<std::vector<v1::KnowledgeItem>> KnowledgeFromJsonLines(
    const std::string& path, const std::optional<google::protobuf::Timestamp>& default_time) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  std::vector<v1::KnowledgeItem> items;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto bad = [&](absl::string_view what) {
      return absl::InvalidArgumentError(absl::StrCat(path, ":", number, ": ", what));
    };
    const Json parsed = Json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (parsed.is_discarded()) return bad("not valid JSON");
    absl::StatusOr<Json> canonical = Canonical(parsed);
    if (!canonical.ok()) return bad(canonical.status().message());
    v1::KnowledgeItem item;
    const auto status = google::protobuf::util::JsonStringToMessage(canonical->dump(), &item);
    if (!status.ok()) return bad(std::string(status.message()));
    if (!item.has_valid_from() && !item.has_learned_at()) {
      if (!default_time) return bad("no validFrom or learnedAt: give one, or pass --time");
      *item.mutable_valid_from() = *default_time;
    }
    items.push_back(std::move(item));
  }
  return items;
}

}  // namespace ella::tools
