#include "knowledge_input.h"

#include <gtest/gtest.h>

#include <fstream>

#include "temp_dir.h"

namespace ella::tools {
namespace {

namespace v1 = ::ella::memory::v1;

google::protobuf::Timestamp At(int64_t seconds) {
  google::protobuf::Timestamp t;
  t.set_seconds(seconds);
  return t;
}

std::string Write(const ella::testing::TempDir& dir, const std::string& lines) {
  const std::string path = dir.Sub("items.jsonl");
  std::ofstream(path) << lines;
  return path;
}

TEST(KnowledgeInputTest, SeedKeysAndProtoKeysMixAndTimeIsTheDefault) {
  ella::testing::TempDir dir;
  const std::string path = Write(
      dir,
      "# seed-format entries\n"
      R"({"subject": "Bob", "predicate": "likes", "value": "jazz", "confidence": 0.5})"
      "\n"
      R"({"subject": "Bob", "predicate": "works_at", "object": "Old Cafe", "text": "Bob works there."})"
      "\n\n"
      R"({"subject": "Bob", "predicate": "knows", "object": "Ann", "source": "conversation",)"
      R"( "validFrom": "2025-05-01T08:00:00Z", "source_event_id": 7})"
      "\n");
  absl::StatusOr<std::vector<v1::KnowledgeItem>> items =
      KnowledgeFromJsonLines(path, At(1746090000));
  ASSERT_TRUE(items.ok()) << items.status();
  ASSERT_EQ(items->size(), 3u);
  EXPECT_EQ((*items)[0].object_literal(), "jazz");
  EXPECT_FLOAT_EQ((*items)[0].confidence(), 0.5f);
  EXPECT_EQ((*items)[0].valid_from().seconds(), 1746090000);  // from --time
  EXPECT_EQ((*items)[1].object(), "Old Cafe");
  EXPECT_EQ((*items)[1].text(), "Bob works there.");
  EXPECT_EQ((*items)[2].source(), v1::KNOWLEDGE_SOURCE_CONVERSATION);
  EXPECT_EQ((*items)[2].source_event_id(), 7u);
  EXPECT_EQ((*items)[2].valid_from().seconds(), 1746086400);  // its own time wins
}

TEST(KnowledgeInputTest, ErrorsNameTheLineAndTheKey) {
  ella::testing::TempDir dir;
  const auto error = [&](const std::string& lines, std::optional<google::protobuf::Timestamp> t) {
    absl::StatusOr<std::vector<v1::KnowledgeItem>> items =
        KnowledgeFromJsonLines(Write(dir, lines), t);
    EXPECT_FALSE(items.ok());
    return std::string(items.status().message());
  };
  const std::string ok = R"({"subject": "A", "predicate": "p", "object": "B"})";
  const std::string unknown =
      error(ok + "\n" + R"({"subject": "A", "predicat": "p"})" + "\n", At(1));
  EXPECT_NE(unknown.find("items.jsonl:2"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("\"predicat\""), std::string::npos) << unknown;
  const std::string no_time = error(ok + "\n", std::nullopt);
  EXPECT_NE(no_time.find("items.jsonl:1"), std::string::npos) << no_time;
  EXPECT_NE(no_time.find("--time"), std::string::npos) << no_time;
  const std::string both =
      error(R"({"subject": "A", "predicate": "p", "value": "x", "objectLiteral": "y"})", At(1));
  EXPECT_NE(both.find("objectLiteral"), std::string::npos) << both;
  EXPECT_NE(error("{not json\n", At(1)).find("items.jsonl:1"), std::string::npos);
  EXPECT_NE(error("[1, 2]\n", At(1)).find("object"), std::string::npos);
}

}  // namespace
}  // namespace ella::tools
