#pragma once

// The backbone's JSON answers turned into the typed outputs, checked: an answer that does not
// fit is INVALID_ARGUMENT naming what is wrong, which the caller logs and asks again for.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "ella/agent/backbone.h"

namespace ella::agent {

/// "HH:MM" (24 h; 24:00 is the end of the day) on the civil day of `day` in `zone`;
/// INVALID_ARGUMENT naming `field` for anything else.
absl::StatusOr<absl::Time> ClockTime(const std::string& text, absl::Time day, absl::TimeZone zone,
                                     const std::string& field);

/// Activities from {"activities": [{"start": "HH:MM", "end": "HH:MM", "description", "place"}]}
/// on the day of `day` in `zone`: in order, start < end, no overlaps.
absl::StatusOr<std::vector<Activity>> ParseActivities(const nlohmann::json& answer, absl::Time day,
                                                      absl::TimeZone zone);
/// {"decision": "nothing"|"revise"|"interact"|"converse", "reason", ...}.
absl::StatusOr<Reaction> ParseReaction(const nlohmann::json& answer, absl::Time day,
                                       absl::TimeZone zone);
/// {"utterance": "...", "end_conversation": bool}.
absl::StatusOr<Utterance> ParseUtterance(const nlohmann::json& answer);
/// {"summary": "..."}.
absl::StatusOr<std::string> ParseSummary(const nlohmann::json& answer);
/// {"importance": 1..10}.
absl::StatusOr<int> ParseImportance(const nlohmann::json& answer);
/// {"facts": [{"subject", "predicate", "object" or "value", "text", "confidence"}]}.
absl::StatusOr<std::vector<ExtractedFact>> ParseFacts(const nlohmann::json& answer);

}  // namespace ella::agent
