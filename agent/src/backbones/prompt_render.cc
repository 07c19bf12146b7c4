#include "backbones/prompt_render.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace ella::agent {

absl::StatusOr<std::string> RenderTemplate(absl::string_view text,
                                           const std::map<std::string, std::string>& values) {
  std::string out;
  size_t pos = 0;
  while (true) {
    const size_t open = text.find("{{", pos);
    if (open == absl::string_view::npos) break;
    const size_t close = text.find("}}", open + 2);
    if (close == absl::string_view::npos) {
      return absl::InvalidArgumentError(absl::StrCat("template: unclosed {{ at offset ", open));
    }
    const std::string key(text.substr(open + 2, close - open - 2));
    auto it = values.find(key);
    if (it == values.end()) {
      return absl::InvalidArgumentError(absl::StrCat("template: no value for {{", key, "}}"));
    }
    absl::StrAppend(&out, text.substr(pos, open - pos), it->second);
    pos = close + 2;
  }
  absl::StrAppend(&out, text.substr(pos));
  return out;
}

std::string DescribeTime(absl::Time time, absl::TimeZone zone) {
  return absl::FormatTime("%A %Y-%m-%d %H:%M", time, zone);
}

std::string FormatMemories(const Memories& memories, absl::TimeZone zone) {
  std::string out;
  for (const RecalledEvent& e : memories.events) {
    absl::StrAppend(&out, "- [", absl::FormatTime("%Y-%m-%d %H:%M", e.time, zone));
    if (!e.place.empty()) absl::StrAppend(&out, " at ", e.place);
    absl::StrAppend(&out, "] ", e.description);
    if (!e.names.empty()) absl::StrAppend(&out, " (with ", FormatList(e.names), ")");
    absl::StrAppend(&out, "\n");
  }
  for (const KnownFact& k : memories.knowledge) {
    absl::StrAppend(&out, "- ",
                    k.text.empty() ? absl::StrCat(k.subject, " ", k.predicate, " ",
                                                  k.object.empty() ? k.value : k.object)
                                   : k.text,
                    "\n");
  }
  return out.empty() ? "(nothing)" : out;
}

std::string FormatActivities(const std::vector<Activity>& activities, absl::TimeZone zone) {
  std::string out;
  for (const Activity& a : activities) {
    absl::StrAppend(&out, "- ", absl::FormatTime("%H:%M", a.start, zone), "-",
                    absl::FormatTime("%H:%M", a.end, zone), " ", a.description, " (", a.place,
                    ")\n");
  }
  return out.empty() ? "(nothing)" : out;
}

std::string FormatConversation(const std::vector<ConversationLine>& lines) {
  std::string out;
  for (const ConversationLine& l : lines) absl::StrAppend(&out, l.speaker, ": ", l.text, "\n");
  return out.empty() ? "(nobody has spoken yet)" : out;
}

std::string FormatList(const std::vector<std::string>& items) {
  if (items.empty()) return "(none)";
  if (items.size() == 1) return items[0];
  return absl::StrCat(absl::StrJoin(std::vector<std::string>(items.begin(), items.end() - 1), ", "),
                      " and ", items.back());
}

std::map<std::string, std::string> CharacterValues(const Character& character, absl::Time now,
                                                   absl::TimeZone zone) {
  return {{"name", character.name},
          {"character", character.description.empty() ? "(no description)" : character.description},
          {"home", character.home.empty() ? "(no home)" : character.home},
          {"groups", FormatList(character.groups)},
          {"goal", character.community_goal.empty() ? "(none)" : character.community_goal},
          {"time", DescribeTime(now, zone)}};
}

}  // namespace ella::agent
