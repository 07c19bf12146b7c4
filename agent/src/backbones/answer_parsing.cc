#include "backbones/answer_parsing.h"

#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "ella/base/status_macros.h"

namespace ella::agent {
namespace {

using Json = nlohmann::json;

absl::Status Malformed(absl::string_view field, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", what));
}

/// A non-empty string member.
absl::StatusOr<std::string> Text(const Json& object, const char* key, const std::string& path) {
  auto it = object.find(key);
  if (it == object.end() || !it->is_string() || it->get<std::string>().empty()) {
    return Malformed(absl::StrCat(path, key), "expected a non-empty string");
  }
  return it->get<std::string>();
}

/// An optional string member ("" when absent or null).
absl::StatusOr<std::string> OptionalText(const Json& object, const char* key,
                                         const std::string& path) {
  auto it = object.find(key);
  if (it == object.end() || it->is_null()) return std::string();
  if (!it->is_string()) return Malformed(absl::StrCat(path, key), "expected a string");
  return it->get<std::string>();
}

}  // namespace

absl::StatusOr<absl::Time> ClockTime(const std::string& text, absl::Time day, absl::TimeZone zone,
                                     const std::string& field) {
  const std::vector<std::string> parts = absl::StrSplit(text, ':');
  int hour = -1, minute = -1;
  if (parts.size() != 2 || !absl::SimpleAtoi(parts[0], &hour) ||
      !absl::SimpleAtoi(parts[1], &minute) || hour < 0 || minute < 0 || minute > 59 || hour > 24 ||
      (hour == 24 && minute != 0)) {
    return Malformed(field, absl::StrCat("expected HH:MM, got \"", text, "\""));
  }
  const absl::CivilDay civil_day = absl::ToCivilDay(day, zone);
  return absl::FromCivil(absl::CivilMinute(civil_day) + hour * 60 + minute, zone);
}

absl::StatusOr<std::vector<Activity>> ParseActivities(const Json& answer, absl::Time day,
                                                      absl::TimeZone zone) {
  if (!answer.is_object()) return Malformed("answer", "expected a JSON object");
  auto it = answer.find("activities");
  if (it == answer.end() || !it->is_array()) return Malformed("activities", "expected an array");
  std::vector<Activity> activities;
  for (size_t i = 0; i < it->size(); ++i) {
    const Json& a = (*it)[i];
    const std::string path = absl::StrCat("activities[", i, "].");
    if (!a.is_object()) return Malformed(path, "expected an object");
    Activity activity;
    for (const auto& [key, out] : {std::pair{"start", &activity.start}, {"end", &activity.end}}) {
      ASSIGN_OR_RETURN(const std::string value, Text(a, key, path));
      ASSIGN_OR_RETURN(*out, ClockTime(value, day, zone, absl::StrCat(path, key)));
    }
    ASSIGN_OR_RETURN(activity.description, Text(a, "description", path));
    ASSIGN_OR_RETURN(activity.place, Text(a, "place", path));
    if (activity.end <= activity.start) return Malformed(path, "ends before it starts");
    if (!activities.empty() && activity.start < activities.back().end) {
      return Malformed(path, "starts before the previous activity ends");
    }
    activities.push_back(std::move(activity));
  }
  return activities;
}

absl::StatusOr<Reaction> ParseReaction(const Json& answer, absl::Time day, absl::TimeZone zone) {
  if (!answer.is_object()) return Malformed("answer", "expected a JSON object");
  ASSIGN_OR_RETURN(const std::string decision, Text(answer, "decision", ""));
  Reaction reaction;
  ASSIGN_OR_RETURN(reaction.reason, OptionalText(answer, "reason", ""));
  if (decision == "nothing") {
    reaction.kind = ReactionKind::kNothing;
  } else if (decision == "revise") {
    reaction.kind = ReactionKind::kReviseSchedule;
    ASSIGN_OR_RETURN(reaction.revised, ParseActivities(answer, day, zone));
  } else if (decision == "interact") {
    reaction.kind = ReactionKind::kInteract;
    ASSIGN_OR_RETURN(reaction.action, Text(answer, "action", ""));
    ASSIGN_OR_RETURN(reaction.target, Text(answer, "target", ""));
    const std::string& action = reaction.action;
    if (action != "enter" && action != "pick" && action != "buy" && action != "put") {
      return Malformed("action",
                       absl::StrCat("expected enter, pick, buy or put, got \"", action, "\""));
    }
  } else if (decision == "converse") {
    reaction.kind = ReactionKind::kConverse;
    ASSIGN_OR_RETURN(reaction.target, Text(answer, "with", ""));
  } else {
    return Malformed("decision", absl::StrCat("expected nothing, revise, interact or converse, "
                                              "got \"",
                                              decision, "\""));
  }
  return reaction;
}

absl::StatusOr<Utterance> ParseUtterance(const Json& answer) {
  if (!answer.is_object()) return Malformed("answer", "expected a JSON object");
  Utterance utterance;
  ASSIGN_OR_RETURN(utterance.text, Text(answer, "utterance", ""));
  if (auto it = answer.find("end_conversation"); it != answer.end() && !it->is_null()) {
    if (!it->is_boolean()) return Malformed("end_conversation", "expected true or false");
    utterance.ends_conversation = it->get<bool>();
  }
  return utterance;
}

absl::StatusOr<std::string> ParseSummary(const Json& answer) {
  if (!answer.is_object()) return Malformed("answer", "expected a JSON object");
  return Text(answer, "summary", "");
}

absl::StatusOr<int> ParseImportance(const Json& answer) {
  if (!answer.is_object()) return Malformed("answer", "expected a JSON object");
  auto it = answer.find("importance");
  if (it == answer.end() || !it->is_number()) return Malformed("importance", "expected a number");
  const double value = it->get<double>();
  if (!(value >= 1 && value <= 10)) return Malformed("importance", "expected 1 to 10");
  return static_cast<int>(std::lround(value));
}

absl::StatusOr<std::vector<ExtractedFact>> ParseFacts(const Json& answer) {
  if (!answer.is_object()) return Malformed("answer", "expected a JSON object");
  auto it = answer.find("facts");
  if (it == answer.end() || !it->is_array()) return Malformed("facts", "expected an array");
  std::vector<ExtractedFact> facts;
  for (size_t i = 0; i < it->size(); ++i) {
    const Json& f = (*it)[i];
    const std::string path = absl::StrCat("facts[", i, "].");
    if (!f.is_object()) return Malformed(path, "expected an object");
    ExtractedFact fact;
    for (const auto& [key, out, required] :
         {std::tuple{"subject", &fact.subject, true},
          std::tuple{"predicate", &fact.predicate, true}, std::tuple{"object", &fact.object, false},
          std::tuple{"value", &fact.value, false}, std::tuple{"text", &fact.text, false}}) {
      ASSIGN_OR_RETURN(*out, required ? Text(f, key, path) : OptionalText(f, key, path));
    }
    if (fact.object.empty() == fact.value.empty()) {
      return Malformed(path, "expected exactly one of object and value");
    }
    if (auto c = f.find("confidence"); c != f.end() && !c->is_null()) {
      if (!c->is_number() || !std::isfinite(c->get<double>()) || c->get<double>() <= 0.0 ||
          c->get<double>() > 1.0) {
        return Malformed(absl::StrCat(path, "confidence"), "expected a number in (0, 1]");
      }
      fact.confidence = c->get<float>();
    }
    facts.push_back(std::move(fact));
  }
  return facts;
}

}  // namespace ella::agent
