#pragma once

// The rules backbone's language: the sentences it says carry their facts in words, and the same
// patterns read them back from what it hears, so that information passes between agents only
// through speech and memory.
#include <optional>
#include <string>
#include <vector>

#include "ella/agent/backbone.h"

namespace ella::agent {

/// A gathering someone invites others to.
struct Gathering {
  std::string name;  ///< "the Green Thumbs party" is named "Green Thumbs party"
  std::string place;
  std::string start;     ///< "HH:MM"
  std::string location;  ///< the place's entrance as "X, Y", "" when the speaker does not know
};

/// "The Green Thumbs party is at Riverside Garden at 15:00, will you come?", then, when the
/// location is known, " Riverside Garden is at (120.0, 340.0)."
std::string InvitationLine(const Gathering& gathering);
/// "I'd love to come to the Green Thumbs party at Riverside Garden at 15:00!"
std::string AcceptanceLine(const Gathering& gathering);
/// "Sorry, I can't come to the Green Thumbs party at 15:00: I'll be busy."
std::string RefusalLine(const Gathering& gathering);

/// The gathering an invitation, acceptance or refusal line names, if it is one.
std::optional<Gathering> ReadInvitation(const std::string& line);
std::optional<Gathering> ReadAcceptance(const std::string& line);
std::optional<Gathering> ReadRefusal(const std::string& line);

/// The places whose location a text states ("Riverside Garden is at (120.0, 340.0)."), as
/// (place, "X, Y").
std::vector<std::pair<std::string, std::string>> ReadLocations(const std::string& text);

/// The facts of a community goal that says the agent's group hosts a party ("Your group Green
/// Thumbs hosts a party at Riverside Garden from 13:30 to 14:00 today."): it organises it, and
/// the party's place and start.
std::vector<ExtractedFact> ReadGoal(const std::string& goal, const std::string& self);

/// The facts in a text of "SPEAKER: line" lines (or one line said to `self`): an invitation
/// makes its gathering's place and start known and the listeners invited (invited_to); an
/// acceptance makes the speaker attend (attends), a refusal decline (declines); a stated
/// location is `PLACE located_at "X, Y"`. A line "NAME said: ..." is NAME's.
std::vector<ExtractedFact> ReadFacts(const std::string& text, const std::string& self);

}  // namespace ella::agent
