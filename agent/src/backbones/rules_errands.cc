#include "backbones/rules_errands.h"

#include <algorithm>
// GCC 12 with ASan reports a false -Wmaybe-uninitialized inside libstdc++'s <regex>.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <regex>
#pragma GCC diagnostic pop

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace ella::agent {
namespace {

const std::regex kQuestGoal(
    R"(You lead (.+?)\. By (\d{1,2}:\d{2}), buy (.+?) from the town's stores and bring them to (.+?)\.)");
const std::regex kErrand(R"(Please buy (.+?) and bring it to (.+?) by (\d{1,2}:\d{2})\.)");
const std::regex kErrandAccepted(
    R"(Sure, I'll buy (.+?) and bring it to (.+?) by (\d{1,2}:\d{2})\.)");
const std::regex kBought(R"(^bought (.+?) at (.+)$)");
const std::regex kNotBought(R"(^could not buy (.+?) at (.+?): )");
const std::regex kDelivered(R"(^put down (.+?) at (.+)$)");

ExtractedFact Fact(std::string subject, std::string predicate, std::string object,
                   std::string value) {
  std::string text = absl::StrCat(subject, " ", predicate, " ", object, value, ".");
  return {std::move(subject), std::move(predicate), std::move(object),
          std::move(value),   std::move(text),      1.0f};
}

std::optional<Errand> MatchErrand(const std::string& line, const std::regex& pattern) {
  std::smatch m;
  if (!std::regex_search(line, m, pattern)) return std::nullopt;
  return Errand{m[1].str(), m[2].str(), m[3].str()};
}

bool Has(const std::vector<KnownFact>& k, const std::string& subject, const std::string& predicate,
         const std::string& value) {
  return std::any_of(k.begin(), k.end(), [&](const KnownFact& f) {
    return f.subject == subject && f.predicate == predicate &&
           (f.value == value || f.object == value);
  });
}

std::string Lookup(const std::vector<KnownFact>& k, const std::string& subject,
                   const std::string& predicate) {
  for (const KnownFact& f : k) {
    if (f.subject == subject && f.predicate == predicate)
      return f.object.empty() ? f.value : f.object;
  }
  return "";
}

}  // namespace

std::vector<ExtractedFact> ReadQuestGoal(const std::string& goal, const std::string& self) {
  std::smatch m;
  if (!std::regex_search(goal, m, kQuestGoal)) return {};
  std::vector<ExtractedFact> facts = {Fact(self, "leads", m[1].str(), "")};
  for (absl::string_view entry : absl::StrSplit(m[3].str(), ", ")) {
    // "1 cake": the count, then the item.
    std::pair<absl::string_view, absl::string_view> parts =
        absl::StrSplit(entry, absl::MaxSplits(' ', 1));
    int count = 0;
    const std::string item(absl::SimpleAtoi(parts.first, &count) ? parts.second : entry);
    facts.push_back(Fact(self, "buys", "", item));
    facts.push_back(Fact(item, "deliver_to", m[4].str(), ""));
    facts.push_back(Fact(item, "due_at", "", m[2].str()));
  }
  return facts;
}

std::string ErrandLine(const Errand& e) {
  return absl::StrCat("Please buy ", e.item, " and bring it to ", e.place, " by ", e.due, ".");
}
std::string ErrandAcceptanceLine(const Errand& e) {
  return absl::StrCat("Sure, I'll buy ", e.item, " and bring it to ", e.place, " by ", e.due, ".");
}
std::optional<Errand> ReadErrand(const std::string& line) { return MatchErrand(line, kErrand); }
std::optional<Errand> ReadErrandAcceptance(const std::string& line) {
  return MatchErrand(line, kErrandAccepted);
}

std::string BoughtEvent(const std::string& item, const std::string& store) {
  return absl::StrCat("bought ", item, " at ", store);
}
std::string NotBoughtEvent(const std::string& item, const std::string& store,
                           const std::string& why) {
  return absl::StrCat("could not buy ", item, " at ", store, ": ", why);
}
std::string DeliveredEvent(const std::string& item, const std::string& place) {
  return absl::StrCat("put down ", item, " at ", place);
}

std::vector<ExtractedFact> ReadActionEvent(const std::string& text, const std::string& self) {
  std::smatch m;
  if (std::regex_search(text, m, kNotBought)) return {Fact(m[2].str(), "lacks", "", m[1].str())};
  if (std::regex_search(text, m, kBought)) return {Fact(self, "bought", "", m[1].str())};
  if (std::regex_search(text, m, kDelivered)) return {Fact(self, "delivered", "", m[1].str())};
  return {};
}

std::vector<Errand> ErrandsOf(const std::vector<KnownFact>& k, const std::string& self) {
  std::vector<Errand> out;
  const bool leader = !Lookup(k, self, "leads").empty();
  for (const KnownFact& f : k) {
    if (f.subject != self || f.predicate != "buys" || f.value.empty()) continue;
    const std::string& item = f.value;
    if (Has(k, self, "delivered", item)) continue;
    if (std::any_of(out.begin(), out.end(), [&](const Errand& e) { return e.item == item; }))
      continue;
    // A leader leaves an item to the member who took it on.
    const bool taken = leader && std::any_of(k.begin(), k.end(), [&](const KnownFact& g) {
                         return g.subject != self && g.predicate == "buys" && g.value == item;
                       });
    if (taken) continue;
    out.push_back({item, Lookup(k, item, "deliver_to"), Lookup(k, item, "due_at")});
  }
  return out;
}

std::optional<Errand> ErrandFor(const std::vector<KnownFact>& k, const std::string& self,
                                const std::string& member) {
  const std::string group = Lookup(k, self, "leads");
  if (group.empty() || !Has(k, member, "member_of", group)) return std::nullopt;
  if (std::any_of(k.begin(), k.end(), [&](const KnownFact& f) {
        return f.subject == member && f.predicate == "buys";
      })) {
    return std::nullopt;  // one errand each
  }
  for (const Errand& e : ErrandsOf(k, self)) {
    if (!Has(k, self, "bought", e.item)) return e;
  }
  return std::nullopt;
}

std::string StoreFor(const std::vector<KnownFact>& k, const std::string& item) {
  for (const KnownFact& f : k) {
    if (f.predicate == "place_type" && f.value == "stores" && !Has(k, f.subject, "lacks", item))
      return f.subject;
  }
  return "";
}

}  // namespace ella::agent
