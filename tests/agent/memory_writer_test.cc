#include "memory_writer.h"

#include <gtest/gtest.h>

#include <cstring>

namespace ella::agent {
namespace {

constexpr uint32_t kFrameSide = 8;

sim::v1::Observation In(const std::string& place) {
  sim::v1::Observation o;
  o.set_width(kFrameSide);
  o.set_height(kFrameSide);
  o.set_rgb(std::string(kFrameSide * kFrameSide * 3, '\x40'));
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) o.add_extrinsics(c == 3 ? 10.0 * (r + 1) : (r == c ? 1 : 0));
  }
  o.set_current_place(place);
  o.set_current_time("2024-06-03T10:00:00");
  return o;
}

FramePerception Seeing(std::vector<std::string> agents, std::vector<std::string> items) {
  FramePerception p;
  p.agents_in_view = std::move(agents);
  p.objects_in_view = std::move(items);
  return p;
}

TEST(MemoryWriterTest, WritesWhatIsNewAndNotWhatIsStillInView) {
  MemoryWriter writer("Alice");
  const sim::v1::Observation bakery = In("Sunrise Bakery");
  const absl::Time t0 = *SimTimeOf(bakery);
  std::vector<v1::Event> first = writer.EventsOf(bakery, Seeing({"Bob", "Alice"}, {"bread"}), t0);
  ASSERT_EQ(first.size(), 3u);
  EXPECT_EQ(first[0].description(), "entered Sunrise Bakery");
  EXPECT_EQ(first[1].description(), "met Bob at Sunrise Bakery");  // not herself
  EXPECT_EQ(first[1].names(0), "Bob");
  EXPECT_EQ(first[1].image().substr(1, 3), "PNG");
  EXPECT_EQ(first[2].description(), "saw bread at Sunrise Bakery");
  EXPECT_DOUBLE_EQ(first[1].location().y(), 20.0);
  EXPECT_EQ(first[1].created_at().seconds(), absl::ToUnixSeconds(t0));

  // A minute later, the same things in view: nothing new.
  EXPECT_TRUE(writer.EventsOf(bakery, Seeing({"Bob"}, {"bread"}), t0 + absl::Minutes(1)).empty());
  // Bob again after half an hour out of view is news again; leaving is an event.
  std::vector<v1::Event> later = writer.EventsOf(In(""), Seeing({"Bob"}, {}), t0 + absl::Hours(1));
  ASSERT_EQ(later.size(), 2u);
  EXPECT_EQ(later[0].description(), "left Sunrise Bakery");
  EXPECT_EQ(later[1].description(), "met Bob outdoors");
}

TEST(MemoryWriterTest, LinesHeardBecomeConversationEventsButNotOwnOnes) {
  MemoryWriter writer("Alice");
  sim::v1::Observation o = In("");
  sim::v1::SpeechEvent* bob = o.add_events();
  bob->set_speaker("Bob");
  bob->set_content("The party is at noon.");
  sim::v1::SpeechEvent* own = o.add_events();
  own->set_speaker("Alice");
  own->set_content("Hello!");
  const std::vector<v1::Event> events = writer.EventsOf(o, Seeing({}, {}), *SimTimeOf(o));
  ASSERT_EQ(events.size(), 2u);  // setting out, and Bob's line
  EXPECT_EQ(events[1].kind(), "conversation");
  EXPECT_EQ(events[1].description(), "Bob said: The party is at noon.");
  EXPECT_EQ(events[1].names(0), "Bob");

  const v1::Event summary = writer.ConversationEvent("We talked.", {"Bob"}, o, *SimTimeOf(o));
  EXPECT_EQ(summary.names(0), "Bob");
  EXPECT_EQ(summary.kind(), "conversation");
}

TEST(MemoryWriterTest, AMalformedClockIsNamed) {
  sim::v1::Observation o = In("");
  o.set_current_time("noon");
  EXPECT_NE(SimTimeOf(o).status().message().find("observation.current_time"), std::string::npos);
}

}  // namespace
}  // namespace ella::agent
