#include "conversations.h"

#include "gtest/gtest.h"

namespace ella::sim {
namespace {

Utterance Line(int64_t step, int speaker, std::vector<int> listeners) {
  return {step, speaker, std::move(listeners), "..."};
}

TEST(ConversationsTest, AnAnsweredLineIsAConversationAMonologueIsNot) {
  EXPECT_TRUE(FindConversations({Line(0, 0, {1}), Line(5, 0, {1})}, 1, {}).empty());
  const auto found =
      FindConversations({Line(0, 0, {1}), Line(5, 1, {0}), Line(9, 0, {1, 2})}, 1, {});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].utterances.size(), 3u);
  EXPECT_EQ(found[0].participants, (std::set<int>{0, 1, 2}));
  EXPECT_EQ(found[0].first_step, 0);
  EXPECT_EQ(found[0].last_step, 9);
}

TEST(ConversationsTest, ASilenceLongerThanTheGapStartsANewOne) {
  const std::vector<Utterance> log{Line(0, 0, {1}), Line(10, 1, {0}), Line(100, 0, {1}),
                                   Line(130, 1, {0})};
  EXPECT_EQ(FindConversations(log, 1, {}).size(), 2u);
  EXPECT_EQ(FindConversations(log, 1, ConversationConfig{200}).size(), 1u);
  // With 10 s steps every reply comes more than 60 s later: no exchange at all.
  EXPECT_TRUE(FindConversations(log, 10, {}).empty());
}

TEST(ConversationsTest, SeparateGroupsTalkingAtOnceAreSeparateConversations) {
  const std::vector<Utterance> log{Line(0, 0, {1}), Line(1, 2, {3}), Line(2, 1, {0}),
                                   Line(3, 3, {2})};
  const auto found = FindConversations(log, 1, {});
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].participants, (std::set<int>{0, 1}));
  EXPECT_EQ(found[1].participants, (std::set<int>{2, 3}));
}

}  // namespace
}  // namespace ella::sim
