#include "ella/agent/rules_backbone.h"

#include <gtest/gtest.h>

#include "absl/time/civil_time.h"

namespace ella::agent {
namespace {

const absl::TimeZone kTown = absl::UTCTimeZone();
absl::Time Clock(int h, int m = 0) {
  return absl::FromCivil(absl::CivilMinute(2024, 6, 3, h, m), kTown);
}

Character Person(const std::string& name, const std::string& home) {
  return {name, "", home, {}, ""};
}

KnownFact F(std::string s, std::string p, std::string o, std::string v = "") {
  return {std::move(s), std::move(p), std::move(o), std::move(v), ""};
}

/// The party's place and time as memory would return them.
std::vector<KnownFact> PartyDetails() {
  return {F("Green Thumbs party", "held_at", "Riverside Garden"),
          F("Green Thumbs party", "starts_at", "", "15:00")};
}

Memories With(std::vector<KnownFact> facts) {
  Memories m;
  m.knowledge = std::move(facts);
  return m;
}

const Activity* At(const DaySchedule& s, const std::string& place) {
  for (const Activity& a : s.activities) {
    if (a.place == place) return &a;
  }
  return nullptr;
}

void ExpectOrderedWithoutOverlaps(const DaySchedule& s) {
  for (size_t i = 0; i < s.activities.size(); ++i) {
    EXPECT_LT(s.activities[i].start, s.activities[i].end) << i;
    if (i > 0) {
      EXPECT_GE(s.activities[i].start, s.activities[i - 1].end) << i;
    }
  }
}

TEST(RulesBackboneTest, PlansTheGatheringItRecallsAndWorkAroundIt) {
  std::unique_ptr<Backbone> rules = MakeRulesBackbone();
  std::vector<KnownFact> facts = PartyDetails();
  facts.push_back(F("Bob", "works_at", "Sunrise Bakery"));
  facts.push_back(F("Bob", "invited_to", "Green Thumbs party"));
  absl::StatusOr<DaySchedule> day =
      rules->Schedule({Person("Bob", "Oak Cottage"), Clock(7), kTown, With(facts)});
  ASSERT_TRUE(day.ok()) << day.status();
  ExpectOrderedWithoutOverlaps(*day);
  const Activity* party = At(*day, "Riverside Garden");
  ASSERT_NE(party, nullptr);
  EXPECT_EQ(party->start, Clock(15));
  EXPECT_EQ(party->end, Clock(17));
  const Activity* work = At(*day, "Sunrise Bakery");
  ASSERT_NE(work, nullptr);
  EXPECT_EQ(work->start, Clock(9));
  EXPECT_EQ(work->end, Clock(15));  // cut short by the party

  // The same day without the invitation in memory: no party.
  facts.pop_back();
  day = rules->Schedule({Person("Bob", "Oak Cottage"), Clock(7), kTown, With(facts)});
  ASSERT_TRUE(day.ok());
  EXPECT_EQ(At(*day, "Riverside Garden"), nullptr);
  // Nor with it declined.
  facts.push_back(F("Bob", "invited_to", "Green Thumbs party"));
  facts.push_back(F("Bob", "declines", "Green Thumbs party"));
  day = rules->Schedule({Person("Bob", "Oak Cottage"), Clock(7), kTown, With(facts)});
  ASSERT_TRUE(day.ok());
  EXPECT_EQ(At(*day, "Riverside Garden"), nullptr);
}

TEST(RulesBackboneTest, AHeardInvitationBecomesFactsAndThenAScheduleEntry) {
  std::unique_ptr<Backbone> rules = MakeRulesBackbone();
  absl::StatusOr<std::vector<ExtractedFact>> facts = rules->ExtractKnowledge(
      {Person("Bob", "Oak Cottage"), Clock(10), kTown,
       "Alice: The Green Thumbs party is at Riverside Garden at 15:00, will you come?"});
  ASSERT_TRUE(facts.ok()) << facts.status();
  std::vector<KnownFact> known;
  bool invited = false;
  for (const ExtractedFact& f : *facts) {
    known.push_back({f.subject, f.predicate, f.object, f.value, f.text});
    invited = invited || (f.subject == "Bob" && f.predicate == "invited_to" &&
                          f.object == "Green Thumbs party");
  }
  EXPECT_TRUE(invited);
  absl::StatusOr<DaySchedule> day =
      rules->Schedule({Person("Bob", "Oak Cottage"), Clock(7), kTown, With(known)});
  ASSERT_TRUE(day.ok());
  const Activity* party = At(*day, "Riverside Garden");
  ASSERT_NE(party, nullptr);
  EXPECT_EQ(party->start, Clock(15));
}

TEST(RulesBackboneTest, AnOrganiserInvitesWhoeverItHasNotInvitedYet) {
  std::unique_ptr<Backbone> rules = MakeRulesBackbone();
  std::vector<KnownFact> facts = PartyDetails();
  facts.push_back(F("Alice", "organizes", "Green Thumbs party"));
  facts.push_back(F("Carol", "invited_to", "Green Thumbs party"));
  ReactionRequest r;
  r.character = Person("Alice", "Maple House");
  r.now = Clock(11);
  r.zone = kTown;
  r.memories = With(facts);
  r.agents_in_view = {"Carol", "Bob"};
  Reaction reaction = rules->React(r);
  EXPECT_EQ(reaction.kind, ReactionKind::kConverse);
  EXPECT_EQ(reaction.target, "Bob");  // Carol is invited already, as far as Alice recalls

  r.agents_in_view = {"Carol"};
  reaction = rules->React(r);
  EXPECT_NE(reaction.kind, ReactionKind::kConverse);
}

TEST(RulesBackboneTest, ARecalledGatheringMissingFromTheScheduleRevisesIt) {
  std::unique_ptr<Backbone> rules = MakeRulesBackbone();
  std::vector<KnownFact> facts = PartyDetails();
  facts.push_back(F("Bob", "attends", "Green Thumbs party"));
  ReactionRequest r;
  r.character = Person("Bob", "Oak Cottage");
  r.now = Clock(12);
  r.zone = kTown;
  r.memories = With(facts);
  r.remaining = {{Clock(12), Clock(17), "free time", "Oak Cottage"}};
  Reaction reaction = rules->React(r);
  ASSERT_EQ(reaction.kind, ReactionKind::kReviseSchedule) << reaction.reason;
  ASSERT_FALSE(reaction.revised.empty());
  EXPECT_GE(reaction.revised.front().start, r.now);
  bool has_party = false;
  for (const Activity& a : reaction.revised) has_party = has_party || a.place == "Riverside Garden";
  EXPECT_TRUE(has_party);

  // Once it is planned there is nothing to react to.
  r.remaining = reaction.revised;
  EXPECT_EQ(rules->React(r).kind, ReactionKind::kNothing);
}

TEST(RulesBackboneTest, AFreeGuestAcceptsABusyOneDeclinesAndTheFactsComeBack) {
  std::unique_ptr<Backbone> rules = MakeRulesBackbone();
  std::vector<KnownFact> organiser = PartyDetails();
  organiser.push_back(F("Alice", "organizes", "Green Thumbs party"));
  UtteranceRequest alice{Person("Alice", "Maple House"),
                         Clock(11),
                         kTown,
                         "Sunrise Bakery",
                         "Bob",
                         With(organiser),
                         {},
                         {}};
  absl::StatusOr<Utterance> invitation = rules->Utter(alice);
  ASSERT_TRUE(invitation.ok());
  EXPECT_EQ(invitation->text,
            "The Green Thumbs party is at Riverside Garden at 15:00, will you come?");

  UtteranceRequest bob{
      Person("Bob", "Oak Cottage"),  Clock(11), kTown, "Sunrise Bakery", "Alice", {},
      {{"Alice", invitation->text}}, {}};
  bob.remaining = {{Clock(11), Clock(17), "free time", "Oak Cottage"}};
  absl::StatusOr<Utterance> yes = rules->Utter(bob);
  ASSERT_TRUE(yes.ok());
  EXPECT_NE(yes->text.find("I'd love to come"), std::string::npos) << yes->text;

  bob.remaining = {{Clock(11), Clock(17), "work at Sunrise Bakery", "Sunrise Bakery"}};
  absl::StatusOr<Utterance> no = rules->Utter(bob);
  ASSERT_TRUE(no.ok());
  EXPECT_NE(no->text.find("can't come"), std::string::npos) << no->text;

  alice.conversation = {{"Alice", invitation->text}, {"Bob", yes->text}};
  absl::StatusOr<Utterance> close = rules->Utter(alice);
  ASSERT_TRUE(close.ok());
  EXPECT_TRUE(close->ends_conversation);

  absl::StatusOr<std::string> summary =
      rules->Summarize({Person("Alice", "Maple House"),
                        Clock(11),
                        kTown,
                        {"Bob"},
                        {{"Alice", invitation->text}, {"Bob", yes->text}}});
  ASSERT_TRUE(summary.ok());
  absl::StatusOr<std::vector<ExtractedFact>> facts =
      rules->ExtractKnowledge({Person("Alice", "Maple House"), Clock(11), kTown, *summary});
  ASSERT_TRUE(facts.ok());
  bool bob_invited = false, bob_attends = false;
  for (const ExtractedFact& f : *facts) {
    bob_invited = bob_invited || (f.subject == "Bob" && f.predicate == "invited_to");
    bob_attends = bob_attends || (f.subject == "Bob" && f.predicate == "attends");
    EXPECT_NE(f.subject, "Alice") << f.predicate;  // the organiser invites nobody to herself
  }
  EXPECT_TRUE(bob_invited);
  EXPECT_TRUE(bob_attends);
}

TEST(RulesBackboneTest, AConversationEndsWithinItsLineLimit) {
  RulesConfig config;
  config.max_conversation_lines = 4;
  std::unique_ptr<Backbone> rules = MakeRulesBackbone(config);
  UtteranceRequest r{Person("Bob", "Oak Cottage"), Clock(11), kTown, "Park", "Carol", {}, {}, {}};
  for (int i = 0; i < 10; ++i) {
    absl::StatusOr<Utterance> line = rules->Utter(r);
    ASSERT_TRUE(line.ok());
    r.conversation.push_back({i % 2 == 0 ? "Bob" : "Carol", line->text});
    if (line->ends_conversation) break;
  }
  EXPECT_LE(r.conversation.size(), 4u);
}

}  // namespace
}  // namespace ella::agent
