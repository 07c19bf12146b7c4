#include "event_input.h"

#include <gtest/gtest.h>

#include <fstream>

#include "temp_dir.h"
#include "test_images.h"

namespace ella::tools {
namespace {

TEST(EventInputTest, ReadsJsonLinesWithRelativeImagePaths) {
  ella::testing::TempDir dir;
  {
    std::ofstream(dir.Sub("scene.png"), std::ios::binary)
        << ella::testing::MakeSceneImage(16, 16, 0, 0, 255, 0, 0);
    std::ofstream out(dir.Sub("events.jsonl"));
    out << "# a comment\n"
        << R"({"time": "2025-05-01T09:00:00Z", "location": [1, 2, 3], "place": "Park",)"
        << R"( "description": "picnic", "image": "scene.png", "names": ["Bob"],)"
        << R"( "attributes": {"mood": "good"}, "kind": "observation"})"
        << "\n\n"
        << R"({"time": "@1746090005", "location": {"x": 4, "y": 5}})"
        << "\n";
  }
  absl::StatusOr<std::vector<ella::memory::v1::Event>> events =
      EventsFromJsonLines(dir.Sub("events.jsonl"));
  ASSERT_TRUE(events.ok()) << events.status();
  ASSERT_EQ(events->size(), 2u);
  EXPECT_EQ((*events)[0].location().z(), 3.0);
  EXPECT_EQ((*events)[0].names(0), "Bob");
  EXPECT_FALSE((*events)[0].image().empty());
  EXPECT_EQ((*events)[1].created_at().seconds(), 1746090005);
  EXPECT_EQ((*events)[1].location().y(), 5.0);
}

TEST(EventInputTest, ErrorsNameTheLine) {
  ella::testing::TempDir dir;
  {
    std::ofstream out(dir.Sub("bad.jsonl"));
    out << R"({"time": "2025-05-01T09:00:00Z"})"
        << "\n"
        << R"({"time": "2025-05-01T09:00:00Z", "descripton": "typo"})"
        << "\n";
  }
  const absl::Status s = EventsFromJsonLines(dir.Sub("bad.jsonl")).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("bad.jsonl:2"), absl::string_view::npos) << s;
  EXPECT_NE(s.message().find("descripton"), absl::string_view::npos) << s;
  {
    std::ofstream out(dir.Sub("notime.jsonl"));
    out << R"({"description": "when?"})"
        << "\n";
  }
  EXPECT_NE(EventsFromJsonLines(dir.Sub("notime.jsonl")).status().message().find("time"),
            absl::string_view::npos);
  {
    std::ofstream out(dir.Sub("broken.jsonl"));
    out << "{not json\n";
  }
  EXPECT_FALSE(EventsFromJsonLines(dir.Sub("broken.jsonl")).ok());
}

}  // namespace
}  // namespace ella::tools
