#pragma once

// Filling the prompt templates (agent/prompts/*.txt): {{key}} placeholders, and the texts the
// five calls put into them.
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "ella/agent/backbone.h"

namespace ella::agent {

/// The template with every {{key}} replaced; INVALID_ARGUMENT naming a placeholder that has no
/// value (a template and its caller out of step).
absl::StatusOr<std::string> RenderTemplate(absl::string_view text,
                                           const std::map<std::string, std::string>& values);

/// "Monday 2024-06-03 14:05".
std::string DescribeTime(absl::Time time, absl::TimeZone zone);
/// One line per event ("- [14:05 at Riverside Garden] text (with Bob)") then one per
/// knowledge item; "(nothing)" when both are empty.
std::string FormatMemories(const Memories& memories, absl::TimeZone zone);
/// One line per activity ("- 09:00-12:00 work at the bakery (Bakery)"); "(nothing)" if none.
std::string FormatActivities(const std::vector<Activity>& activities, absl::TimeZone zone);
/// One line per line said ("Bob: hello"); "(nobody has spoken yet)" if none.
std::string FormatConversation(const std::vector<ConversationLine>& lines);
/// "a, b and c"; "(none)" if empty.
std::string FormatList(const std::vector<std::string>& items);

/// The placeholders every template may use about the agent: name, character, home, groups,
/// goal, time.
std::map<std::string, std::string> CharacterValues(const Character& character, absl::Time now,
                                                   absl::TimeZone zone);

}  // namespace ella::agent
