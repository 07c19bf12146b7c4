// The object layer: association of object observations (paper section 4.1.1).
#include <gtest/gtest.h>

#include "engine_fixture.h"
#include "spatial_helpers.h"

namespace ella::engine {
namespace {

using testing::kDay1;
using testing::kHour;

class ObjectLayerTest : public testing::EngineTest {
 protected:
  void SetUp() override {
    EngineTest::SetUp();
    CreateAgent("ann");
  }
  std::vector<ObjectUpdate> Observe(const std::vector<ObjectObservation>& o, TimeMicros t) {
    absl::StatusOr<std::vector<ObjectUpdate>> u =
        engine_->spatial().ObserveObjects("ann", "", t, o);
    EXPECT_TRUE(u.ok()) << u.status();
    return u.ok() ? *u : std::vector<ObjectUpdate>{};
  }
  std::vector<SpatialObject> All() {
    ObjectQuery q;
    q.include_points = true;
    return *engine_->spatial().ListObjects("ann", q);
  }
};

TEST_F(ObjectLayerTest, TheSameObjectSeenFromTwoViewsMerges) {
  testing::SyntheticWorld world;
  world.boxes.push_back({{5, -1, 0}, {6, 0, 1}, {220, 30, 30}, 7});  // a red crate
  const auto first = testing::ObserveObjects(world, {0, 0, 1.5}, {5.5, -0.5, 0.5}, {{7, "crate"}});
  const auto second =
      testing::ObserveObjects(world, {1, -3, 1.5}, {5.5, -0.5, 0.5}, {{7, "crate"}});
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(second.size(), 1u);
  const auto a = Observe(first, kDay1);
  const auto b = Observe(second, kDay1 + kHour);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_FALSE(a[0].merged);
  EXPECT_TRUE(b[0].merged);
  EXPECT_EQ(a[0].object_id, b[0].object_id);
  const std::vector<SpatialObject> objects = All();
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].observations, 2u);
  EXPECT_EQ(objects[0].first_seen, kDay1);
  EXPECT_EQ(objects[0].last_seen, kDay1 + kHour);
  EXPECT_GT(objects[0].points.size(), first[0].points.size());  // the second face was added
  EXPECT_NEAR(objects[0].centroid.x, 5.5, 0.5);
}

TEST_F(ObjectLayerTest, DistinctObjectsStayApart) {
  testing::SyntheticWorld world;
  world.boxes.push_back({{5, -2, 0}, {6, -1, 1}, {220, 30, 30}, 1});     // red crate
  world.boxes.push_back({{5, 1, 0}, {6, 2, 1}, {220, 30, 30}, 2});       // same look, elsewhere
  world.boxes.push_back({{8, -0.5, 0}, {9, 0.5, 1}, {30, 30, 220}, 3});  // blue crate
  const auto seen = testing::ObserveObjects(world, {0, 0, 1.5}, {6, 0, 0.5},
                                            {{1, "crate"}, {2, "crate"}, {3, "crate"}});
  ASSERT_EQ(seen.size(), 3u);
  const auto u = Observe(seen, kDay1);
  ASSERT_EQ(u.size(), 3u);
  for (const ObjectUpdate& x : u) EXPECT_FALSE(x.merged);
  // Seen again from the same place: each merges into its own object.
  const auto again = Observe(seen, kDay1 + 1);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(again[i].merged);
    EXPECT_EQ(again[i].object_id, u[i].object_id);
  }
  // An overlapping object of another colour does not merge (visual similarity).
  world.boxes[0].color = {30, 200, 30};
  const auto green = testing::ObserveObjects(world, {0, 0, 1.5}, {6, 0, 0.5}, {{1, "crate"}});
  EXPECT_FALSE(Observe(green, kDay1 + 2)[0].merged);
  EXPECT_EQ(All().size(), 4u);
}

TEST_F(ObjectLayerTest, OnlyTheSameTagAndPlaceMatchAlsoAfterReopening) {
  testing::SyntheticWorld world;
  world.boxes.push_back({{5, -1, 0}, {6, 0, 1}, {220, 30, 30}, 7});
  std::vector<ObjectObservation> crate =
      testing::ObserveObjects(world, {0, 0, 1.5}, {5.5, -0.5, 0.5}, {{7, "crate"}});
  ASSERT_EQ(crate.size(), 1u);
  const uint64_t id = Observe(crate, kDay1)[0].object_id;
  std::vector<ObjectObservation> box = crate;
  box[0].tag = "box";  // the same points under another tag: another object
  const std::vector<ObjectUpdate> as_box = Observe(box, kDay1 + 1);
  EXPECT_FALSE(as_box[0].merged);
  const auto indoors = engine_->spatial().ObserveObjects("ann", "Bakery", kDay1 + 2, crate);
  ASSERT_TRUE(indoors.ok()) << indoors.status();
  EXPECT_FALSE((*indoors)[0].merged);  // another place
  Reopen();                            // the objects are indexed again as they load
  const ObjectUpdate again = Observe(crate, kDay1 + 3)[0];
  EXPECT_TRUE(again.merged);
  EXPECT_EQ(again.object_id, id);
  const ObjectUpdate box_again = Observe(box, kDay1 + 4)[0];
  EXPECT_TRUE(box_again.merged);
  EXPECT_EQ(box_again.object_id, as_box[0].object_id);
  EXPECT_EQ(All().size(), 3u);
}

TEST_F(ObjectLayerTest, AMovingAgentIsTrackedByAppearance) {
  testing::SyntheticWorld world;
  world.boxes.push_back({{5, -2, 0}, {5.5, -1.5, 1.8}, {230, 40, 40}, 1});  // Bob, in red
  world.boxes.push_back({{5, 2, 0}, {5.5, 2.5, 1.8}, {40, 40, 230}, 2});    // Cai, in blue
  const std::map<uint32_t, std::string> tags = {{1, "agent"}, {2, "agent"}};
  const auto u1 = Observe(testing::ObserveObjects(world, {0, 0, 1.5}, {6, 0, 1}, tags), kDay1);
  ASSERT_EQ(u1.size(), 2u);
  // One second later both have walked 3 m: no overlap with where they were.
  world.boxes[0].min.x() += 3, world.boxes[0].max.x() += 3;
  world.boxes[1].min.y() -= 1, world.boxes[1].max.y() -= 1;
  world.boxes[1].min.x() += 3, world.boxes[1].max.x() += 3;
  const auto u2 =
      Observe(testing::ObserveObjects(world, {0, 0, 1.5}, {8, 0, 1}, tags), kDay1 + 1000000);
  ASSERT_EQ(u2.size(), 2u);
  EXPECT_TRUE(u2[0].merged);
  EXPECT_TRUE(u2[1].merged);
  EXPECT_EQ(u2[0].object_id, u1[0].object_id);  // red stays red, blue stays blue
  EXPECT_EQ(u2[1].object_id, u1[1].object_id);
  const SpatialObject bob = *engine_->spatial().GetObject("ann", u1[0].object_id);
  EXPECT_TRUE(bob.dynamic);
  EXPECT_NEAR(bob.centroid.x, 8.0, 0.5);  // where it was seen last
  EXPECT_EQ(bob.observations, 2u);
}

TEST_F(ObjectLayerTest, QueriesByTagAndNearAPoint) {
  std::vector<ObjectObservation> obs;
  const auto make = [](const std::string& tag, double x, float colour) {
    ObjectObservation o;
    o.tag = tag;
    o.points = {{x, 0, 0.5}, {x + 0.2, 0, 0.5}};
    o.feature = {colour, 1.0f - colour, 0.5f};
    return o;
  };
  obs = {make("bench", 0, 0.1f), make("bench", 20, 0.9f), make("tree", 5, 0.5f)};
  Observe(obs, kDay1);
  ObjectQuery q;
  q.tags = {"bench"};
  EXPECT_EQ(engine_->spatial().ListObjects("ann", q)->size(), 2u);
  q.tags.clear();
  q.near = Vec3{19, 0, 0};
  q.radius_m = 16;
  const std::vector<SpatialObject> near = *engine_->spatial().ListObjects("ann", q);
  ASSERT_EQ(near.size(), 2u);
  EXPECT_EQ(near[0].tag, "bench");  // nearest first
  EXPECT_NEAR(near[0].centroid.x, 20.1, 1e-6);
  EXPECT_EQ(near[1].tag, "tree");
  EXPECT_TRUE(near[0].points.empty());  // points only when asked for
  EXPECT_EQ(engine_->spatial().GetObject("ann", 99).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(ObjectLayerTest, BadObservationsAreRejectedWithoutPartialWrites) {
  ObjectObservation good;
  good.tag = "bench";
  good.points = {{1, 1, 0}};
  good.feature = {1, 0};
  ObjectObservation bad = good;
  bad.points[0].y = std::nan("");
  absl::Status s = engine_->spatial().ObserveObjects("ann", "", kDay1, {good, bad}).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("observations[1].points[0]"), std::string::npos) << s;
  bad = good;
  bad.points.clear();
  EXPECT_EQ(engine_->spatial().ObserveObjects("ann", "", kDay1, {bad}).status().code(),
            absl::StatusCode::kInvalidArgument);
  bad = good;
  bad.feature = {0, 0};
  EXPECT_EQ(engine_->spatial().ObserveObjects("ann", "", kDay1, {bad}).status().code(),
            absl::StatusCode::kInvalidArgument);
  bad = good;
  bad.tag.clear();
  EXPECT_EQ(engine_->spatial().ObserveObjects("ann", "", kDay1, {bad}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(All().empty());
}

}  // namespace
}  // namespace ella::engine
