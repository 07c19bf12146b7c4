#include "backbones/rules_phrases.h"

#include <algorithm>
#include <regex>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "backbones/rules_errands.h"

namespace ella::agent {
namespace {

// A gathering's name, place and start as the lines above write them.
const std::regex kInvitation(R"(The (.+?) is at (.+?) at (\d{1,2}:\d{2}), will you come\?)");
const std::regex kAcceptance(R"(I'd love to come to the (.+?) at (.+?) at (\d{1,2}:\d{2})!)");
const std::regex kLocation(R"(([A-Z][^.?!()]*?) is at \((-?\d+(?:\.\d+)?, -?\d+(?:\.\d+)?)\))");
const std::regex kGoalParty(
    R"(Your group (.+?) hosts a party at (.+?) from (\d{1,2}:\d{2}) to (\d{1,2}:\d{2}))");
const std::regex kRefusal(R"(Sorry, I can't come to the (.+?) at (\d{1,2}:\d{2}): I'll be busy\.)");

std::optional<Gathering> Match(const std::string& line, const std::regex& pattern, bool has_place) {
  std::smatch m;
  if (!std::regex_search(line, m, pattern)) return std::nullopt;
  if (has_place) return Gathering{m[1].str(), m[2].str(), m[3].str(), ""};
  return Gathering{m[1].str(), "", m[2].str(), ""};
}

ExtractedFact Fact(std::string subject, std::string predicate, std::string object,
                   std::string value, std::string text) {
  return {std::move(subject), std::move(predicate), std::move(object),
          std::move(value),   std::move(text),      1.0f};
}

/// "NAME: line" or "NAME said: line", NAME being capitalised words; otherwise nobody's.
struct Said {
  std::string speaker, line;
};
Said Attributed(absl::string_view raw) {
  const size_t colon = raw.find(": ");
  if (colon == absl::string_view::npos || colon > 60) return {"", std::string(raw)};
  absl::string_view name = raw.substr(0, colon);
  absl::ConsumeSuffix(&name, " said");
  const std::vector<absl::string_view> words = absl::StrSplit(name, ' ');
  const bool names = words.size() <= 4 && std::all_of(words.begin(), words.end(), [](auto w) {
                       return !w.empty() && absl::ascii_isupper(static_cast<unsigned char>(w[0]));
                     });
  if (!names) return {"", std::string(raw)};
  return {std::string(name), std::string(raw.substr(colon + 2))};
}

}  // namespace

std::string InvitationLine(const Gathering& g) {
  std::string line =
      absl::StrCat("The ", g.name, " is at ", g.place, " at ", g.start, ", will you come?");
  if (!g.location.empty()) absl::StrAppend(&line, " ", g.place, " is at (", g.location, ").");
  return line;
}

std::vector<std::pair<std::string, std::string>> ReadLocations(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kLocation);
       it != std::sregex_iterator(); ++it) {
    out.emplace_back((*it)[1].str(), (*it)[2].str());
  }
  return out;
}

std::vector<ExtractedFact> ReadGoal(const std::string& goal, const std::string& self) {
  std::smatch m;
  if (!std::regex_search(goal, m, kGoalParty)) return {};
  const std::string party = absl::StrCat(m[1].str(), " party");
  return {Fact(self, "organizes", party, "", absl::StrCat(self, " organizes the ", party, ".")),
          Fact(party, "held_at", m[2].str(), "",
               absl::StrCat("The ", party, " is at ", m[2].str(), ".")),
          Fact(party, "starts_at", "", m[3].str(),
               absl::StrCat("The ", party, " starts at ", m[3].str(), "."))};
}

std::string AcceptanceLine(const Gathering& g) {
  return absl::StrCat("I'd love to come to the ", g.name, " at ", g.place, " at ", g.start, "!");
}

std::string RefusalLine(const Gathering& g) {
  return absl::StrCat("Sorry, I can't come to the ", g.name, " at ", g.start, ": I'll be busy.");
}

std::optional<Gathering> ReadInvitation(const std::string& line) {
  return Match(line, kInvitation, true);
}
std::optional<Gathering> ReadAcceptance(const std::string& line) {
  return Match(line, kAcceptance, true);
}
std::optional<Gathering> ReadRefusal(const std::string& line) {
  return Match(line, kRefusal, false);
}

std::vector<ExtractedFact> ReadFacts(const std::string& text, const std::string& self) {
  std::vector<Said> said;
  std::vector<std::string> speakers;
  for (absl::string_view raw : absl::StrSplit(text, '\n', absl::SkipWhitespace())) {
    Said s = Attributed(raw);
    if (!s.speaker.empty() &&
        std::find(speakers.begin(), speakers.end(), s.speaker) == speakers.end()) {
      speakers.push_back(s.speaker);
    }
    said.push_back(std::move(s));
  }
  // The listeners of a line: everyone else in the conversation, or this agent for a line heard
  // alone.
  const auto Listeners = [&](const std::string& speaker) {
    std::vector<std::string> out;
    for (const std::string& p : speakers) {
      if (p != speaker) out.push_back(p);
    }
    if (out.empty() && speaker != self) out.push_back(self);
    return out;
  };
  std::vector<ExtractedFact> facts;
  for (const Said& s : said) {
    if (std::optional<Gathering> g = ReadInvitation(s.line)) {
      facts.push_back(Fact(g->name, "held_at", g->place, "",
                           absl::StrCat("The ", g->name, " is at ", g->place, ".")));
      for (const auto& [place, location] : ReadLocations(s.line)) {
        facts.push_back(Fact(place, "located_at", "", location,
                             absl::StrCat(place, " is at (", location, ").")));
      }
      facts.push_back(Fact(g->name, "starts_at", "", g->start,
                           absl::StrCat("The ", g->name, " starts at ", g->start, ".")));
      const std::vector<std::string> listeners = Listeners(s.speaker);
      for (const std::string& who : listeners) {
        facts.push_back(Fact(who, "invited_to", g->name, "",
                             absl::StrCat(who, " is invited to the ", g->name, ".")));
      }
    } else if (std::optional<Errand> e = ReadErrand(s.line)) {
      const std::vector<std::string> listeners = Listeners(s.speaker);
      for (const std::string& who : listeners) {
        facts.push_back(Fact(who, "buys", "", e->item, absl::StrCat(who, " buys ", e->item, ".")));
      }
      facts.push_back(Fact(e->item, "deliver_to", e->place, "",
                           absl::StrCat("The ", e->item, " goes to ", e->place, ".")));
      facts.push_back(Fact(e->item, "due_at", "", e->due,
                           absl::StrCat("The ", e->item, " is due at ", e->due, ".")));
    } else if (std::optional<Gathering> a = ReadAcceptance(s.line)) {
      const std::string who = s.speaker.empty() ? self : s.speaker;
      facts.push_back(
          Fact(who, "attends", a->name, "", absl::StrCat(who, " will come to the ", a->name, ".")));
    } else if (std::optional<Gathering> r = ReadRefusal(s.line)) {
      const std::string who = s.speaker.empty() ? self : s.speaker;
      facts.push_back(Fact(who, "declines", r->name, "",
                           absl::StrCat(who, " will not come to the ", r->name, ".")));
    }
  }
  return facts;
}

}  // namespace ella::agent
