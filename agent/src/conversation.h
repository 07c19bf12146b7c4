#pragma once

// A conversation the agent is in. Speech is heard by everyone in range, so an opening line
// names whom it is for ("Hey Bob Smith! ..."); later lines belong to the conversation of the
// two who speak them. It ends when one side says a closing line, or on silence.
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "ella/agent/backbone.h"

namespace ella::agent {

struct Conversation {
  std::string partner;
  std::vector<ConversationLine> lines;
  absl::Time started;
  int silent_steps = 0;  ///< steps since the partner last spoke
  bool ended = false;    ///< a closing line was said
};

inline std::string OpeningLine(const std::string& partner, const std::string& text) {
  return absl::StrCat("Hey ", partner, "! ", text);
}

/// Whether `content` opens a conversation with `self`; its text without the greeting if so.
inline bool OpensWith(const std::string& self, const std::string& content, std::string* text) {
  const std::string greeting = absl::StrCat("Hey ", self, "! ");
  if (!absl::StartsWith(content, greeting)) return false;
  *text = content.substr(greeting.size());
  return true;
}

}  // namespace ella::agent
