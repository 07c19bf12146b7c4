#include "backbones/prompt_render.h"

#include <gtest/gtest.h>

#include "absl/time/civil_time.h"
#include "backbones/answer_parsing.h"
#include "backbones/prompt_texts.h"

namespace ella::agent {
namespace {

const absl::TimeZone kTownZone = absl::UTCTimeZone();

TEST(PromptRenderTest, FillsEveryPlaceholderAndNamesAMissingOne) {
  absl::StatusOr<std::string> text =
      RenderTemplate("{{a}} and {{b}}, {{a}}", {{"a", "1"}, {"b", "2"}});
  ASSERT_TRUE(text.ok()) << text.status();
  EXPECT_EQ(*text, "1 and 2, 1");
  EXPECT_NE(RenderTemplate("{{a}} {{c}}", {{"a", "1"}}).status().message().find("{{c}}"),
            std::string::npos);
  EXPECT_FALSE(RenderTemplate("{{a", {{"a", "1"}}).ok());
}

TEST(PromptRenderTest, TheFivePromptsAndTheSystemPromptAreCompiledIn) {
  for (const char* name : {"system", "schedule", "reaction", "utterance", "summary", "knowledge"}) {
    std::optional<absl::string_view> text = PromptText(name);
    ASSERT_TRUE(text.has_value()) << name;
    EXPECT_NE(text->find("{{name}}"), absl::string_view::npos) << name;
  }
  EXPECT_FALSE(PromptText("nonexistent").has_value());
}

TEST(PromptRenderTest, MemoriesListsAndConversationsReadAsText) {
  Memories m;
  m.events.push_back({absl::FromCivil(absl::CivilMinute(2024, 6, 3, 14, 5), kTownZone),
                      "Riverside Garden",
                      "met Bob",
                      {"Bob", "Carol"}});
  m.knowledge.push_back({"Bob", "lives_at", "Oak Cottage", "", "Bob lives at Oak Cottage."});
  EXPECT_EQ(FormatMemories(m, kTownZone),
            "- [2024-06-03 14:05 at Riverside Garden] met Bob (with Bob and Carol)\n"
            "- Bob lives at Oak Cottage.\n");
  EXPECT_EQ(FormatMemories({}, kTownZone), "(nothing)");
  EXPECT_EQ(FormatList({"a", "b", "c"}), "a, b and c");
  EXPECT_EQ(FormatConversation({{"Bob", "hi"}}), "Bob: hi\n");
}

TEST(AnswerParsingTest, FactsNeedAnObjectOrAValueAndAConfidenceInRange) {
  const auto parse = [](const char* json) { return ParseFacts(nlohmann::json::parse(json)); };
  EXPECT_TRUE(parse(R"({"facts": []})").ok());
  EXPECT_FALSE(parse(R"({"facts": [{"subject": "a", "predicate": "p"}]})").ok());
  EXPECT_FALSE(
      parse(R"({"facts": [{"subject": "a", "predicate": "p", "object": "b", "value": "1"}]})")
          .ok());
  EXPECT_FALSE(
      parse(R"({"facts": [{"subject": "a", "predicate": "p", "value": "1", "confidence": 2}]})")
          .ok());
}

TEST(AnswerParsingTest, ScheduleTimesAreOnTheDayPlannedAndInOrder) {
  const absl::Time day = absl::FromCivil(absl::CivilMinute(2024, 6, 3, 7, 0), kTownZone);
  const auto parse = [&](const char* json) {
    return ParseActivities(nlohmann::json::parse(json), day, kTownZone);
  };
  absl::StatusOr<std::vector<Activity>> ok = parse(
      R"({"activities": [{"start": "22:00", "end": "24:00", "description": "sleep", "place": "home"}]})");
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ((*ok)[0].end, absl::FromCivil(absl::CivilMinute(2024, 6, 4, 0, 0), kTownZone));
  EXPECT_FALSE(
      parse(R"({"activities": [{"start": "9", "end": "10:00", "description": "x", "place": "p"}]})")
          .ok());
  EXPECT_FALSE(
      parse(
          R"({"activities": [{"start": "10:00", "end": "09:00", "description": "x", "place": "p"}]})")
          .ok());
}

}  // namespace
}  // namespace ella::agent
