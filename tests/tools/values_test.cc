#include "values.h"

#include <gtest/gtest.h>

namespace ella::tools {
namespace {

TEST(ValuesTest, ParsesTheTimeFormatsPeopleType) {
  const int64_t day1 = 1746090000;  // 2025-05-01T09:00:00Z
  for (const char* text : {"2025-05-01T09:00:00Z", "2025-05-01T11:00:00+02:00",
                           "2025-05-01 09:00:00", "2025-05-01 09:00", "@1746090000"}) {
    absl::StatusOr<google::protobuf::Timestamp> t = ParseTime(text, "time");
    ASSERT_TRUE(t.ok()) << text << ": " << t.status();
    EXPECT_EQ(t->seconds(), day1) << text;
  }
  EXPECT_EQ(ParseTime("2025-05-01T09:00:00.250Z", "time")->nanos(), 250000000);
  EXPECT_FALSE(ParseTime("yesterday", "time").ok());
  google::protobuf::Timestamp t;
  t.set_seconds(day1);
  EXPECT_EQ(FormatTime(t), "2025-05-01T09:00:00Z");
}

TEST(ValuesTest, ParsesLocationsAndPairs) {
  absl::StatusOr<ella::memory::v1::Vec3> v = ParseLocation("1.5,-2,3", "location");
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v->y(), -2.0);
  EXPECT_EQ(ParseLocation("4,5", "location")->z(), 0.0);
  EXPECT_FALSE(ParseLocation("1", "location").ok());
  EXPECT_FALSE(ParseLocation("nan,1", "location").ok());
  auto pairs = ParsePairs({"a=1", "b=x=y"}, "attr");
  ASSERT_TRUE(pairs.ok());
  EXPECT_EQ(pairs->at("b"), "x=y");
  EXPECT_FALSE(ParsePairs({"novalue"}, "attr").ok());
}

}  // namespace
}  // namespace ella::tools
