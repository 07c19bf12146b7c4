#include "ella/agent/openai_backbone.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>

#include "absl/time/civil_time.h"
#include "fake_chat_server.h"

namespace ella::agent {
namespace {

using testing::FakeChatServer;
using testing::RecordedReply;

const absl::TimeZone kUtc = absl::UTCTimeZone();
const absl::Time kMorning = absl::FromCivil(absl::CivilMinute(2024, 6, 3, 7, 0), kUtc);

Character Alice() {
  return {"Alice",
          "a baker who loves gardening",
          "Maple House",
          {"Green Thumbs"},
          "organise the Green Thumbs party"};
}

Memories Remembered() {
  Memories m;
  m.events.push_back({kMorning - absl::Hours(20),
                      "Riverside Garden",
                      "Carol said the party needs more guests",
                      {"Carol"}});
  m.knowledge.push_back({"Bob", "lives_at", "Oak Cottage", "", "Bob lives at Oak Cottage."});
  return m;
}

ReactionRequest BobInView() {
  ReactionRequest r;
  r.character = Alice();
  r.now = kMorning + absl::Hours(3);
  r.zone = kUtc;
  r.place = "Sunrise Bakery";
  r.memories = Remembered();
  r.agents_in_view = {"Bob"};
  return r;
}

class OpenAiBackboneTest : public ::testing::Test {
 protected:
  std::unique_ptr<Backbone> Make(OpenAiConfig config = {}) {
    config.base_url = server_.base_url();
    config.model = "recorded";
    config.initial_backoff = std::chrono::milliseconds(0);
    absl::StatusOr<std::unique_ptr<Backbone>> backbone = MakeOpenAiBackbone(config);
    EXPECT_TRUE(backbone.ok()) << backbone.status();
    return backbone.ok() ? *std::move(backbone) : nullptr;
  }
  /// The user message of the i-th request.
  std::string Prompt(size_t i) const {
    return server_.requests().at(i)["messages"][1]["content"].get<std::string>();
  }

  FakeChatServer server_;
};

TEST_F(OpenAiBackboneTest, PlaysARecordedDayAndPromptsCarryTheMemories) {
  server_.Play(FakeChatServer::LoadRecording(ELLA_AGENT_TEST_DATA "/recorded_model.jsonl"));
  std::unique_ptr<Backbone> backbone = Make();

  ScheduleRequest day{Alice(), kMorning, kUtc, Remembered()};
  absl::StatusOr<DaySchedule> schedule = backbone->Schedule(day);
  ASSERT_TRUE(schedule.ok()) << schedule.status();
  ASSERT_EQ(schedule->activities.size(), 2u);
  EXPECT_EQ(schedule->activities[1].place, "Riverside Garden");
  EXPECT_EQ(schedule->activities[1].start,
            absl::FromCivil(absl::CivilMinute(2024, 6, 3, 15, 0), kUtc));
  // What memory returned is in the prompt, as are the character and the goal.
  EXPECT_NE(Prompt(0).find("Carol said the party needs more guests"), std::string::npos);
  EXPECT_NE(Prompt(0).find("Bob lives at Oak Cottage."), std::string::npos);
  EXPECT_NE(Prompt(0).find("organise the Green Thumbs party"), std::string::npos);
  EXPECT_NE(Prompt(0).find("Monday 2024-06-03 07:00"), std::string::npos);

  const Reaction reaction = backbone->React(BobInView());
  EXPECT_EQ(reaction.kind, ReactionKind::kConverse);
  EXPECT_EQ(reaction.target, "Bob");
  EXPECT_NE(Prompt(1).find("agents Bob"), std::string::npos);

  UtteranceRequest talk{
      Alice(), kMorning + absl::Hours(3), kUtc, "Sunrise Bakery", "Bob", Remembered(), {}, {}};
  absl::StatusOr<Utterance> line = backbone->Utter(talk);
  ASSERT_TRUE(line.ok()) << line.status();
  EXPECT_NE(line->text.find("Riverside Garden at 15:00"), std::string::npos);
  EXPECT_FALSE(line->ends_conversation);

  SummaryRequest summary{
      Alice(), talk.now, kUtc, {"Bob"}, {{"Alice", line->text}, {"Bob", "Yes!"}}};
  absl::StatusOr<std::string> said = backbone->Summarize(summary);
  ASSERT_TRUE(said.ok()) << said.status();
  EXPECT_NE(Prompt(3).find("Alice: The Green Thumbs party"), std::string::npos);

  absl::StatusOr<std::vector<ExtractedFact>> facts =
      backbone->ExtractKnowledge({Alice(), talk.now, kUtc, *said});
  ASSERT_TRUE(facts.ok()) << facts.status();
  ASSERT_EQ(facts->size(), 2u);
  EXPECT_EQ((*facts)[0].object, "Green Thumbs party");
  EXPECT_EQ((*facts)[1].value, "15:00");
  EXPECT_FLOAT_EQ((*facts)[1].confidence, 0.9f);
  EXPECT_NE(Prompt(4).find(*said), std::string::npos);

  const BackboneStats stats = backbone->stats();
  EXPECT_EQ(stats.calls, 5u);
  EXPECT_EQ(stats.retries, 0u);
  // JSON mode and the model are asked for.
  EXPECT_EQ(server_.requests()[0]["response_format"]["type"], "json_object");
  EXPECT_EQ(server_.requests()[0]["model"], "recorded");
}

TEST_F(OpenAiBackboneTest, MalformedAnswersAreAskedForAgain) {
  server_.Play({{"not json at all"},
                {"{\"decision\": \"dance\"}"},
                {"{\"decision\": \"interact\", \"action\": \"buy\", \"target\": \"seeds\"}"}});
  std::unique_ptr<Backbone> backbone = Make();
  const Reaction reaction = backbone->React(BobInView());
  EXPECT_EQ(reaction.kind, ReactionKind::kInteract);
  EXPECT_EQ(reaction.action, "buy");
  EXPECT_EQ(server_.requests().size(), 3u);
  EXPECT_EQ(backbone->stats().retries, 2u);
  EXPECT_EQ(backbone->stats().fallbacks, 0u);
}

TEST_F(OpenAiBackboneTest, ImportanceIsRatedFromTheEventAndCheckedInRange) {
  server_.Play({{"{\"importance\": 11}"}, {"{\"importance\": 8}"}});
  std::unique_ptr<Backbone> backbone = Make();
  absl::StatusOr<int> rated = backbone->RateImportance(
      {Alice(), kMorning, kUtc, "conversation", "Bob said: the party moved to 16:00"});
  ASSERT_TRUE(rated.ok()) << rated.status();
  EXPECT_EQ(*rated, 8);  // 11 is out of range: asked again
  EXPECT_EQ(backbone->stats().retries, 1u);
  EXPECT_NE(Prompt(0).find("Bob said: the party moved to 16:00"), std::string::npos);
  EXPECT_NE(Prompt(0).find("conversation"), std::string::npos);
}

TEST_F(OpenAiBackboneTest, AReactionFallsBackToNothingAndIsCounted) {
  server_.Play({{"[]"}, {"{\"decision\": \"converse\"}"}, {"{}"}});
  std::unique_ptr<Backbone> backbone = Make();
  const Reaction reaction = backbone->React(BobInView());
  EXPECT_EQ(reaction.kind, ReactionKind::kNothing);
  EXPECT_EQ(backbone->stats().fallbacks, 1u);
  EXPECT_EQ(server_.requests().size(), 3u);
}

TEST_F(OpenAiBackboneTest, AScheduleThatOverlapsIsRejectedWithTheReason) {
  const std::string overlapping =
      "{\"activities\": [{\"start\": \"09:00\", \"end\": \"12:00\", \"description\": \"a\", "
      "\"place\": \"P\"}, {\"start\": \"11:00\", \"end\": \"13:00\", \"description\": \"b\", "
      "\"place\": \"Q\"}]}";
  server_.Play({{overlapping}, {overlapping}});
  OpenAiConfig config;
  config.max_attempts = 2;
  std::unique_ptr<Backbone> backbone = Make(config);
  absl::StatusOr<DaySchedule> schedule = backbone->Schedule({Alice(), kMorning, kUtc, {}});
  EXPECT_EQ(schedule.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(schedule.status().message().find("activities[1].: starts before the previous"),
            std::string::npos)
      << schedule.status();
  EXPECT_NE(schedule.status().message().find("attempt 2 of 2"), std::string::npos);
}

TEST_F(OpenAiBackboneTest, ATimeoutIsReportedAsSuch) {
  server_.Play({{"{\"summary\": \"late\"}", 200, /*held=*/true}});
  OpenAiConfig config;
  config.timeout = std::chrono::milliseconds(200);
  config.max_attempts = 1;
  std::unique_ptr<Backbone> backbone = Make(config);
  absl::StatusOr<std::string> summary = backbone->Summarize({Alice(), kMorning, kUtc, {"Bob"}, {}});
  server_.ReleaseHeld();  // the server may answer now (the client has given up)
  EXPECT_EQ(summary.status().code(), absl::StatusCode::kDeadlineExceeded) << summary.status();
  EXPECT_NE(summary.status().message().find("within 200 ms"), std::string::npos);
}

TEST_F(OpenAiBackboneTest, ARefusedKeyIsNotRetriedAndNamesTheVariable) {
  setenv("ELLA_TEST_LLM_KEY", "sk-test", 1);
  server_.Play({{"", 401}, {"{\"summary\": \"unused\"}"}});
  OpenAiConfig config;
  config.api_key_env = "ELLA_TEST_LLM_KEY";
  std::unique_ptr<Backbone> backbone = Make(config);
  absl::StatusOr<std::string> summary = backbone->Summarize({Alice(), kMorning, kUtc, {"Bob"}, {}});
  EXPECT_EQ(summary.status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_NE(summary.status().message().find("$ELLA_TEST_LLM_KEY"), std::string::npos);
  EXPECT_EQ(server_.requests().size(), 1u);
  EXPECT_EQ(server_.last_authorization(), "Bearer sk-test");
  unsetenv("ELLA_TEST_LLM_KEY");
}

TEST_F(OpenAiBackboneTest, ServerErrorsAreRetriedAndAnUnreachableEndpointIsNamed) {
  server_.Play({{"", 503}, {"{\"summary\": \"fine\"}"}});
  std::unique_ptr<Backbone> backbone = Make();
  absl::StatusOr<std::string> summary = backbone->Summarize({Alice(), kMorning, kUtc, {"Bob"}, {}});
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(*summary, "fine");

  OpenAiConfig nowhere;
  nowhere.base_url = "http://127.0.0.1:1/v1";  // nothing listens on port 1
  nowhere.model = "m";
  nowhere.max_attempts = 1;
  absl::StatusOr<std::unique_ptr<Backbone>> lost = MakeOpenAiBackbone(nowhere);
  ASSERT_TRUE(lost.ok());
  absl::StatusOr<std::string> none = (*lost)->Summarize({Alice(), kMorning, kUtc, {"Bob"}, {}});
  EXPECT_EQ(none.status().code(), absl::StatusCode::kUnavailable) << none.status();
  EXPECT_NE(none.status().message().find("127.0.0.1:1"), std::string::npos);
}

TEST_F(OpenAiBackboneTest, TracesEveryPromptAndAnswer) {
  const std::string trace =
      (std::filesystem::temp_directory_path() / ("ella-trace-" + std::to_string(getpid())))
          .string();
  std::filesystem::remove(trace);
  server_.Play({{"oops"}, {"{\"utterance\": \"Hello Bob!\", \"end_conversation\": true}"}});
  OpenAiConfig config;
  config.trace_path = trace;
  std::unique_ptr<Backbone> backbone = Make(config);
  absl::StatusOr<Utterance> line =
      backbone->Utter({Alice(), kMorning, kUtc, "Sunrise Bakery", "Bob", Remembered(), {}, {}});
  ASSERT_TRUE(line.ok()) << line.status();
  EXPECT_TRUE(line->ends_conversation);
  std::ifstream in(trace);
  std::vector<nlohmann::json> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(nlohmann::json::parse(l));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["call"], "utterance");
  EXPECT_EQ(lines[0]["answer"], "oops");
  EXPECT_NE(lines[0]["status"].get<std::string>().find("not JSON"), std::string::npos);
  EXPECT_EQ(lines[1]["status"], "ok");
  EXPECT_NE(lines[1]["prompt"].get<std::string>().find("talking with Bob"), std::string::npos);
  std::filesystem::remove(trace);
}

TEST(OpenAiConfigTest, BadConfigsNameTheField) {
  OpenAiConfig config;
  config.model = "m";
  config.base_url = "ftp://x";
  EXPECT_NE(MakeOpenAiBackbone(config).status().message().find("base_url"), std::string::npos);
  config.base_url = "http://127.0.0.1:8000/v1";
  config.model = "";
  EXPECT_NE(MakeOpenAiBackbone(config).status().message().find("model"), std::string::npos);
  config.model = "m";
  config.max_attempts = 0;
  EXPECT_NE(MakeOpenAiBackbone(config).status().message().find("max_attempts"), std::string::npos);
}

}  // namespace
}  // namespace ella::agent
