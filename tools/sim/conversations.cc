#include "conversations.h"

namespace ella::sim {

std::vector<Conversation> FindConversations(const std::vector<Utterance>& log, double step_s,
                                            const ConversationConfig& config) {
  std::vector<Conversation> open;
  for (size_t i = 0; i < log.size(); ++i) {
    const Utterance& u = log[i];
    Conversation* into = nullptr;
    for (auto it = open.rbegin(); it != open.rend(); ++it)
      if ((u.step - it->last_step) * step_s <= config.max_gap_s &&
          it->participants.count(u.speaker)) {
        into = &*it;
        break;
      }
    if (!into) {
      open.push_back({});
      into = &open.back();
      into->first_step = u.step;
    }
    into->utterances.push_back(i);
    into->speakers.insert(u.speaker);
    into->participants.insert(u.speaker);
    into->participants.insert(u.listeners.begin(), u.listeners.end());
    into->last_step = u.step;
  }
  std::vector<Conversation> counted;
  for (Conversation& c : open)
    if (c.speakers.size() >= 2) counted.push_back(std::move(c));
  return counted;
}

}  // namespace ella::sim
