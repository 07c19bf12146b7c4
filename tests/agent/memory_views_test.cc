// The agent's memory path against a real memory server on loopback: facts heard in a
// conversation are written as knowledge, a later contradicting statement supersedes them, and
// what Context returns is what the rules backbone plans from.
#include "memory_views.h"

#include <gtest/gtest.h>

#include "ella/agent/rules_backbone.h"
#include "server_fixture.h"

namespace ella::agent {
namespace {

const absl::TimeZone kClockZone = absl::UTCTimeZone();
const absl::Time kDay = absl::FromUnixSeconds(::ella::testing::kDay1Seconds);  // 09:00

class MemoryViewsTest : public ::ella::testing::ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    v1::CreateAgentRequest create;
    create.set_agent_id("bob");
    ASSERT_TRUE(client_->CreateAgent(create).ok());
    ASSERT_TRUE(client_->DeclarePredicates(ConversationPredicates("bob")).ok());
  }

  /// Bob hears a line at `time` and writes what it states.
  void Hear(const std::string& line, absl::Time time) {
    absl::StatusOr<std::vector<ExtractedFact>> facts =
        rules_->ExtractKnowledge({bob_, time, kClockZone, line});
    ASSERT_TRUE(facts.ok()) << facts.status();
    ASSERT_FALSE(facts->empty());
    absl::StatusOr<v1::AddKnowledgeResponse> written =
        client_->AddKnowledge(KnowledgeWriteOf("bob", *facts, 0, time));
    ASSERT_TRUE(written.ok()) << written.status();
  }

  /// Bob's day as planned from what Context returns at `time`.
  DaySchedule PlanAt(absl::Time time) {
    v1::ContextRequest request;
    request.set_agent_id("bob");
    *request.mutable_time() = TimestampOf(time);
    request.set_text("Things Bob should consider for the schedule today.");
    request.set_top_items(20);
    absl::StatusOr<v1::ContextResponse> context = client_->Context(request);
    EXPECT_TRUE(context.ok()) << context.status();
    if (!context.ok()) return {};
    absl::StatusOr<DaySchedule> day =
        rules_->Schedule({bob_, time, kClockZone, MemoriesOf(*context)});
    EXPECT_TRUE(day.ok()) << day.status();
    return day.ok() ? *day : DaySchedule{};
  }

  static const Activity* Party(const DaySchedule& day) {
    for (const Activity& a : day.activities) {
      if (a.place == "Riverside Garden") return &a;
    }
    return nullptr;
  }

  Character bob_{"Bob", "", "Oak Cottage", {}, ""};
  std::unique_ptr<Backbone> rules_ = MakeRulesBackbone();
};

TEST_F(MemoryViewsTest, AHeardInvitationIsPlannedAndALaterChangeSupersedesIt) {
  Hear("Alice: The Green Thumbs party is at Riverside Garden at 15:00, will you come?", kDay);
  const DaySchedule first = PlanAt(kDay + absl::Minutes(30));
  const Activity* party = Party(first);
  ASSERT_NE(party, nullptr);
  EXPECT_EQ(absl::FormatTime("%H:%M", party->start, kClockZone), "15:00");

  Hear("Alice: The Green Thumbs party is at Riverside Garden at 16:00, will you come?",
       kDay + absl::Hours(1));
  const DaySchedule second = PlanAt(kDay + absl::Hours(2));
  party = Party(second);
  ASSERT_NE(party, nullptr);
  EXPECT_EQ(absl::FormatTime("%H:%M", party->start, kClockZone), "16:00");
  for (const Activity& a : second.activities) {
    EXPECT_FALSE(a.place == "Riverside Garden" &&
                 absl::FormatTime("%H:%M", a.start, kClockZone) == "15:00");
  }
}

TEST(MemoryViewsConversionTest, ContextBecomesEventsAndFacts) {
  v1::ContextResponse context;
  v1::Event* e = context.add_events()->mutable_event();
  *e->mutable_created_at() = TimestampOf(kDay);
  e->set_place("Park");
  e->set_description("saw Carol");
  e->add_names("Carol");
  v1::KnowledgeItem* k = context.add_items()->mutable_item();
  k->set_subject("Carol");
  k->set_predicate("starts_at");
  k->set_object_literal("10:00");
  const Memories m = MemoriesOf(context);
  ASSERT_EQ(m.events.size(), 1u);
  EXPECT_EQ(m.events[0].time, kDay);
  EXPECT_EQ(m.events[0].names, std::vector<std::string>{"Carol"});
  ASSERT_EQ(m.knowledge.size(), 1u);
  EXPECT_EQ(m.knowledge[0].value, "10:00");
  EXPECT_EQ(TimeOf(TimestampOf(kDay + absl::Milliseconds(5))), kDay + absl::Milliseconds(5));

  const v1::AddKnowledgeRequest write =
      KnowledgeWriteOf("bob", {{"Bob", "attends", "Party", "", "Bob will come.", 0.5f}}, 42, kDay);
  ASSERT_EQ(write.items_size(), 1);
  EXPECT_EQ(write.items(0).source(), v1::KNOWLEDGE_SOURCE_CONVERSATION);
  EXPECT_EQ(write.items(0).source_event_id(), 42u);
  EXPECT_FLOAT_EQ(write.items(0).confidence(), 0.5f);
  EXPECT_TRUE(write.create_missing_nodes());
}

}  // namespace
}  // namespace ella::agent
