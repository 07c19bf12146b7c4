#include "ella/server/proto_convert.h"

#include <gtest/gtest.h>

namespace ella::server {
namespace {

TEST(ProtoConvertTest, TimestampsRoundTripIncludingBeforeTheEpoch) {
  for (engine::TimeMicros t : {0LL, 1LL, -1LL, 1746090000123456LL, -62135596800LL * 1000000}) {
    const google::protobuf::Timestamp ts = ToTimestamp(t);
    EXPECT_GE(ts.nanos(), 0);
    EXPECT_EQ(*FromTimestamp(ts, "t"), t);
  }
}

TEST(ProtoConvertTest, TimestampsOutsideTheValidRangeNameTheField) {
  google::protobuf::Timestamp ts;
  ts.set_nanos(1000000000);
  absl::Status s = FromTimestamp(ts, "events[2].created_at").status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("events[2].created_at"), absl::string_view::npos);
  ts.set_nanos(0);
  ts.set_seconds(253402300800);  // 10000-01-01
  EXPECT_FALSE(FromTimestamp(ts, "t").ok());
}

TEST(ProtoConvertTest, RetrieveDefaultsAndEqualWeights) {
  v1::RetrieveRequest request;
  request.mutable_time()->set_seconds(100);
  request.set_top_k(3);
  absl::StatusOr<engine::RetrievalQuery> q = FromProto(request);
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(q->time, 100000000);
  EXPECT_FALSE(q->location.has_value());
  EXPECT_EQ(q->params.epsilon_m, engine::RetrievalParams::kDefaultEpsilonM);
  EXPECT_EQ(q->params.recency_decay_per_hour, engine::RetrievalParams::kDefaultRecencyDecayPerHour);
  EXPECT_EQ(q->params.proximity_weight, q->params.recency_weight);
  EXPECT_FALSE(q->filter.created.created_after.has_value());

  request.mutable_weights()->set_relevance(2.0);
  request.set_epsilon_m(0.25);
  request.mutable_location()->set_x(1);
  request.mutable_filter()->mutable_created_before()->set_seconds(50);
  q = FromProto(request);
  EXPECT_EQ(q->params.proximity_weight, 0.0);
  EXPECT_EQ(q->params.relevance_weight, 2.0);
  EXPECT_EQ(q->params.epsilon_m, 0.25);
  ASSERT_TRUE(q->location.has_value());
  EXPECT_EQ(q->filter.created.created_before, 50000000);
}

TEST(ProtoConvertTest, RetrieveRequiresTimeAndAKnownMode) {
  v1::RetrieveRequest request;
  EXPECT_EQ(FromProto(request).status().message(), "time: required");
  request.mutable_time();
  request.set_mode(static_cast<v1::RetrieveMode>(77));
  EXPECT_NE(FromProto(request).status().message().find("mode"), absl::string_view::npos);
}

TEST(ProtoConvertTest, EventsNeedCreationTimeAndMustNotSetLastAccess) {
  v1::Event event;
  EXPECT_EQ(FromProto(event, "events[0]").status().message(), "events[0].created_at: required");
  event.mutable_created_at()->set_seconds(5);
  event.mutable_last_accessed_at()->set_seconds(6);
  EXPECT_NE(FromProto(event, "events[0]").status().message().find("events[0].last_accessed_at"),
            std::string::npos);
  event.clear_last_accessed_at();
  event.add_names("Bob");
  (*event.mutable_attributes())["k"] = "v";
  absl::StatusOr<engine::Event> e = FromProto(event, "events[0]");
  ASSERT_TRUE(e.ok());
  v1::Event back;
  ToProto(*e, back);
  EXPECT_EQ(back.names(0), "Bob");
  EXPECT_EQ(back.attributes().at("k"), "v");
  EXPECT_EQ(back.created_at().seconds(), 5);
  EXPECT_FALSE(back.has_location());
}

}  // namespace
}  // namespace ella::server
