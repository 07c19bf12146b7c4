#pragma once

#include <memory>

#include "absl/time/time.h"
#include "ella/agent/backbone.h"

namespace ella::agent {

/// The deterministic offline backbone (the default): everything runs without a model. It
/// decides only from its inputs — the character, the schedule and what memory returned — so a
/// memory that forgets or never heard a fact shows in what the agent does.
///
/// Knowledge it understands (subject predicate object|value): `SELF lives_at PLACE`,
/// `SELF works_at PLACE`, `SELF member_of GROUP`, `GROUP meets_at PLACE`,
/// `GATHERING held_at PLACE`, `GATHERING starts_at HH:MM`, `SELF organizes GATHERING`,
/// `NAME invited_to|attends|declines GATHERING`, `PLACE located_at "X, Y"`,
/// `PLACE place_type stores`; the errands of a quest (rules_errands.h): `NAME buys ITEM`,
/// `ITEM deliver_to PLACE`, `ITEM due_at HH:MM`, `SELF leads GROUP`, `STORE lacks ITEM`,
/// `SELF bought|delivered ITEM`. It also reads these facts from the community goal and from
/// the texts of recalled events.
struct RulesConfig {
  int wake_hour = 7;            ///< the day starts at home
  int work_start_hour = 9;      ///< work (or free time) from here
  int work_end_hour = 17;       ///< to here
  int evening_hour = 21;        ///< home from here to midnight
  int group_meeting_hour = 18;  ///< a group that meets somewhere meets at this hour
  absl::Duration gathering_length = absl::Hours(2);  ///< a party or meeting lasts this long
  int max_conversation_lines = 6;  ///< a conversation closes after this many lines
  /// An organiser visits each place it knows for this long, inviting whoever is there.
  absl::Duration invitation_visit = absl::Minutes(40);
  /// An errand's visit to one store, to buy its item.
  absl::Duration errand_visit = absl::Minutes(20);
};

std::unique_ptr<Backbone> MakeRulesBackbone(const RulesConfig& config = {});

}  // namespace ella::agent
