#pragma once

// The rules backbone's errands (the Leadership Quest): a leader's goal lists items to buy and
// bring to a place by a time; the leader asks the members of its group it meets to buy one
// each ("Please buy cake and bring it to Riverside Garden by 11:00."), buys the rest itself,
// and everyone with an errand goes round the stores it knows until one sells the item, then
// brings it. Facts, all read back from the goal, the lines and the agent's action events:
// `NAME buys ITEM` (value), `ITEM deliver_to PLACE`, `ITEM due_at HH:MM`, `SELF leads GROUP`,
// `STORE lacks ITEM` (a failed purchase), `SELF bought ITEM`, `SELF delivered ITEM`.
#include <optional>
#include <string>
#include <vector>

#include "ella/agent/backbone.h"

namespace ella::agent {

struct Errand {
  std::string item, place, due;  ///< bring `item` to `place` by `due` ("HH:MM")
};

/// The facts of a leader's goal ("You lead Club. By 11:00, buy 1 cake, 1 tea from the town's
/// stores and bring them to Corner Market. ..."): it leads the group and buys every item.
std::vector<ExtractedFact> ReadQuestGoal(const std::string& goal, const std::string& self);

/// "Please buy cake and bring it to Corner Market by 11:00."
std::string ErrandLine(const Errand& errand);
/// "Sure, I'll buy cake and bring it to Corner Market by 11:00."
std::string ErrandAcceptanceLine(const Errand& errand);
std::optional<Errand> ReadErrand(const std::string& line);
std::optional<Errand> ReadErrandAcceptance(const std::string& line);

/// The action events the agent writes, as the rules read them back.
std::string BoughtEvent(const std::string& item, const std::string& store);
std::string NotBoughtEvent(const std::string& item, const std::string& store,
                           const std::string& why);
std::string DeliveredEvent(const std::string& item, const std::string& place);
/// Facts of one such event for `self` (bought, lacks, delivered); none for other texts.
std::vector<ExtractedFact> ReadActionEvent(const std::string& text, const std::string& self);

/// The errands `self` still has: items it buys that it has not delivered, and, for a leader,
/// not one another agent took on.
std::vector<Errand> ErrandsOf(const std::vector<KnownFact>& knowledge, const std::string& self);
/// An errand the leader `self` can hand to `member` of its group, if any.
std::optional<Errand> ErrandFor(const std::vector<KnownFact>& knowledge, const std::string& self,
                                const std::string& member);
/// The first store it knows (`PLACE place_type stores`) not known to lack the item; "" none.
std::string StoreFor(const std::vector<KnownFact>& knowledge, const std::string& item);

}  // namespace ella::agent
