// What counts as "a conversation" in the evaluations' reports.
//
// Utterances are converse actions that at least one agent heard. Taken in step order, an
// utterance continues the most recent conversation that its speaker took part in (spoke in, or
// heard a line of) no more than `max_gap_s` earlier; otherwise it starts a new one. Everyone who
// spoke or heard joins the conversation. A conversation counts once at least two different
// agents have spoken in it: a line nobody answered is not a conversation.
#pragma once

#include <cstdint>
#include <set>
#include <vector>

#include "world.h"

namespace ella::sim {

struct ConversationConfig {
  double max_gap_s = 60;  ///< longest silence within one conversation
};

struct Conversation {
  std::vector<size_t> utterances;  ///< indices into the world's log
  std::set<int> speakers;
  std::set<int> participants;  ///< speakers and listeners
  int64_t first_step = 0;
  int64_t last_step = 0;
};

// The conversations (two or more speakers) in an utterance log, in order of their first line.
std::vector<Conversation> FindConversations(const std::vector<Utterance>& log, double step_s,
                                            const ConversationConfig& config);

}  // namespace ella::sim
