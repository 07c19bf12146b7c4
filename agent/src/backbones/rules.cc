#include <algorithm>
#include <mutex>
#include <optional>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "backbones/answer_parsing.h"
#include "backbones/prompt_render.h"
#include "backbones/rules_errands.h"
#include "backbones/rules_phrases.h"
#include "ella/agent/rules_backbone.h"

namespace ella::agent {
namespace {

/// Time with nothing planned (work hours without work, the afternoon, between meetings).
constexpr absl::string_view kFreeTime = "free time";

/// The object or value of the first fact (subject, predicate); "" when memory has none.
std::string Lookup(const Memories& m, const std::string& subject, const std::string& predicate) {
  for (const KnownFact& f : m.knowledge) {
    if (f.subject == subject && f.predicate == predicate)
      return f.object.empty() ? f.value : f.object;
  }
  return "";
}

bool KnowsValue(const Memories& m, const std::string& subject, const std::string& predicate,
                const std::string& value) {
  return std::any_of(m.knowledge.begin(), m.knowledge.end(), [&](const KnownFact& f) {
    return f.subject == subject && f.predicate == predicate && f.value == value;
  });
}

bool Knows(const Memories& m, const std::string& subject, const std::string& predicate,
           const std::string& object) {
  return std::any_of(m.knowledge.begin(), m.knowledge.end(), [&](const KnownFact& f) {
    return f.subject == subject && f.predicate == predicate && f.object == object;
  });
}

/// The gathering's place and start, if memory has both.
std::optional<Gathering> Details(const Memories& m, const std::string& name) {
  Gathering g{name, Lookup(m, name, "held_at"), Lookup(m, name, "starts_at"), ""};
  if (g.place.empty() || g.start.empty()) return std::nullopt;
  g.location = Lookup(m, g.place, "located_at");
  return g;
}

/// Gatherings the agent organises, was invited to or agreed to attend, and has not declined.
std::vector<Gathering> GatheringsToAttend(const Memories& m, const std::string& self) {
  std::vector<Gathering> out;
  // Its own gatherings first: when two are at the same time, it goes to the one it organises.
  std::vector<const KnownFact*> facts;
  for (const KnownFact& f : m.knowledge) facts.push_back(&f);
  std::stable_partition(facts.begin(), facts.end(),
                        [](const KnownFact* f) { return f->predicate == "organizes"; });
  for (const KnownFact* fact : facts) {
    const KnownFact& f = *fact;
    if (f.subject != self || f.object.empty()) continue;
    if (f.predicate != "organizes" && f.predicate != "invited_to" && f.predicate != "attends") {
      continue;
    }
    if (Knows(m, self, "declines", f.object)) continue;
    std::optional<Gathering> g = Details(m, f.object);
    if (g && std::none_of(out.begin(), out.end(),
                          [&](const Gathering& o) { return o.name == g->name; })) {
      out.push_back(*g);
    }
  }
  return out;
}

/// "HH:MM" on the civil day of `day`; nothing for a malformed time.
std::optional<absl::Time> At(const std::string& hh_mm, absl::Time day, absl::TimeZone zone) {
  absl::StatusOr<absl::Time> t = ClockTime(hh_mm, day, zone, "time");
  return t.ok() ? std::optional<absl::Time>(*t) : std::nullopt;
}

/// What the backbone reads: the community goal's facts first (the goal is given, not
/// recalled), then the knowledge memory returned, then the facts stated in the recalled events,
/// newest first (for memories that keep only text, as Generative Agents' stream does).
Memories Understood(const Memories& m, const Character& c) {
  Memories out;
  out.events = m.events;
  std::vector<ExtractedFact> goal = ReadGoal(c.community_goal, c.name);
  for (ExtractedFact& f : ReadQuestGoal(c.community_goal, c.name)) goal.push_back(f);
  for (ExtractedFact& f : goal) {
    out.knowledge.push_back({f.subject, f.predicate, f.object, f.value, f.text});
  }
  out.knowledge.insert(out.knowledge.end(), m.knowledge.begin(), m.knowledge.end());
  std::vector<const RecalledEvent*> newest(m.events.size());
  for (size_t i = 0; i < m.events.size(); ++i) newest[i] = &m.events[i];
  std::stable_sort(
      newest.begin(), newest.end(),
      [](const RecalledEvent* a, const RecalledEvent* b) { return a->time > b->time; });
  for (const RecalledEvent* e : newest) {
    std::vector<ExtractedFact> stated = ReadFacts(e->description, c.name);
    for (ExtractedFact& f : ReadActionEvent(e->description, c.name)) stated.push_back(f);
    for (ExtractedFact& f : stated) {
      out.knowledge.push_back({f.subject, f.predicate, f.object, f.value, f.text});
    }
  }
  return out;
}

class RulesBackbone : public Backbone {
 public:
  explicit RulesBackbone(const RulesConfig& config) : config_(config) {}

  absl::StatusOr<DaySchedule> Schedule(const ScheduleRequest& r) override {
    Count();
    return DaySchedule{PlanDay(r.character, Understood(r.memories, r.character), r.now, r.zone)};
  }

  Reaction React(const ReactionRequest& request) override {
    Count();
    ReactionRequest r = request;
    r.memories = Understood(request.memories, request.character);
    const std::string& self = r.character.name;
    if (std::optional<Reaction> errand = ErrandReaction(r)) return *errand;
    // An organiser invites whoever it meets and has not invited yet (as far as it recalls).
    for (const std::string& other : r.agents_in_view) {
      if (other == self) continue;
      if (std::optional<Gathering> g = Uninvited(r.memories, self, other)) {
        return {ReactionKind::kConverse,
                absl::StrCat("invite ", other, " to the ", g->name),
                {},
                "",
                other};
      }
    }
    // A gathering it is going to that the rest of the schedule lacks: plan the day again.
    for (const Gathering& g : GatheringsToAttend(r.memories, self)) {
      const std::optional<absl::Time> start = At(g.start, r.now, r.zone);
      if (!start || *start <= r.now) continue;
      const bool planned =
          std::any_of(r.remaining.begin(), r.remaining.end(),
                      [&](const Activity& a) { return a.place == g.place && a.start == *start; });
      if (planned) continue;
      std::vector<Activity> rest = RestOfDay(r);
      // A gathering that loses to an earlier commitment at the same time changes nothing.
      if (std::none_of(rest.begin(), rest.end(), [&](const Activity& a) {
            return a.place == g.place && a.start == *start;
          })) {
        continue;
      }
      return {ReactionKind::kReviseSchedule,
              absl::StrCat("going to the ", g.name, " at ", g.place, " at ", g.start), rest, "",
              ""};
    }
    return {ReactionKind::kNothing, "nothing new to react to", {}, "", ""};
  }

  absl::StatusOr<Utterance> Utter(const UtteranceRequest& request) override {
    Count();
    UtteranceRequest r = request;
    r.memories = Understood(request.memories, request.character);
    const std::string& self = r.character.name;
    const std::optional<Gathering> to_invite = Uninvited(r.memories, self, r.partner);
    const std::optional<Errand> to_ask = ErrandFor(r.memories.knowledge, self, r.partner);
    if (r.conversation.empty()) {
      if (to_ask) return Utterance{ErrandLine(*to_ask), false};
      if (to_invite) return Utterance{InvitationLine(*to_invite), false};
      return Utterance{absl::StrCat("Hello ", r.partner, ", nice to see you!"), false};
    }
    const ConversationLine& last = r.conversation.back();
    if (last.speaker != self) {
      if (std::optional<Gathering> g = ReadInvitation(last.text)) {
        return Utterance{Busy(*g, r) ? RefusalLine(*g) : AcceptanceLine(*g), false};
      }
      if (std::optional<Errand> e = ReadErrand(last.text)) {
        return Utterance{ErrandAcceptanceLine(*e), false};
      }
      if (ReadErrandAcceptance(last.text)) return Utterance{"Thank you, see you there!", true};
      if (ReadAcceptance(last.text)) return Utterance{"Great, see you there!", true};
      if (ReadRefusal(last.text)) return Utterance{"Maybe next time, then!", true};
    }
    if (static_cast<int>(r.conversation.size()) + 1 >= config_.max_conversation_lines) {
      return Utterance{"I have to go now. Goodbye!", true};
    }
    if (to_invite && !Said(r.conversation, self, InvitationLine(*to_invite))) {
      return Utterance{InvitationLine(*to_invite), false};
    }
    return Utterance{absl::StrCat("Nice talking to you, ", r.partner, ". See you!"), true};
  }

  absl::StatusOr<std::string> Summarize(const SummaryRequest& r) override {
    Count();
    // The lines themselves: their facts are in words, and knowledge extraction reads them back.
    return absl::StrCat(r.character.name, " talked with ", FormatList(r.participants), ".\n",
                        FormatConversation(r.conversation));
  }

  absl::StatusOr<std::vector<ExtractedFact>> ExtractKnowledge(const KnowledgeRequest& r) override {
    Count();
    return ReadFacts(r.text, r.character.name);
  }

  absl::StatusOr<int> RateImportance(const ImportanceRequest& r) override {
    Count();
    // Generative Agents rates with the model; here by what the event is: news from others first.
    if (ReadInvitation(r.description) || ReadAcceptance(r.description) ||
        ReadRefusal(r.description)) {
      return 8;
    }
    if (r.kind == "conversation") return 5;
    if (r.kind == "action") return 4;
    if (r.kind == "observation") return absl::StartsWith(r.description, "met ") ? 3 : 2;
    return 1;
  }

  BackboneStats stats() const override {
    std::lock_guard lock(mu_);
    return stats_;
  }

 private:
  void Count() {
    std::lock_guard lock(mu_);
    ++stats_.calls;
  }

  /// Home, work or free time, group meetings and the gatherings it is going to.
  std::vector<Activity> PlanDay(const Character& c, const Memories& m, absl::Time now,
                                absl::TimeZone zone,
                                const std::vector<std::string>& held = {}) const {
    const absl::CivilMinute midnight(absl::ToCivilDay(now, zone));
    const auto hour = [&](int h) { return absl::FromCivil(midnight + h * 60, zone); };
    std::string home = !c.home.empty() ? c.home : Lookup(m, c.name, "lives_at");
    if (home.empty()) home = "home";
    const std::string work = Lookup(m, c.name, "works_at");
    std::vector<Activity> base = {
        {hour(config_.wake_hour), hour(config_.work_start_hour), "morning at home", home},
        work.empty() ? Activity{hour(config_.work_start_hour), hour(config_.work_end_hour),
                                std::string(kFreeTime), home}
                     : Activity{hour(config_.work_start_hour), hour(config_.work_end_hour),
                                absl::StrCat("work at ", work), work},
        {hour(config_.work_end_hour), hour(config_.evening_hour), std::string(kFreeTime), home},
        {hour(config_.evening_hour), hour(24), "evening at home", home}};

    // Free time out of the house: the first place it knows the way to that is not home.
    for (const KnownFact& f : m.knowledge) {
      if (f.predicate == "located_at" && f.subject != home) {
        for (Activity& a : base) {
          if (a.description == kFreeTime && a.start == hour(config_.work_start_hour)) {
            a.place = f.subject;
          }
        }
        break;
      }
    }
    std::vector<Activity> fixed = InvitationRounds(c, m, now, zone);
    for (Activity& a : ErrandRounds(c, m, now, zone, held)) fixed.push_back(std::move(a));
    for (const Gathering& g : GatheringsToAttend(m, c.name)) {
      if (std::optional<absl::Time> start = At(g.start, now, zone)) {
        fixed.push_back({*start, *start + config_.gathering_length,
                         absl::StrCat("attend the ", g.name), g.place});
      }
    }
    std::vector<std::string> groups = c.groups;
    for (const KnownFact& f : m.knowledge) {
      if (f.subject == c.name && f.predicate == "member_of" && !f.object.empty() &&
          std::find(groups.begin(), groups.end(), f.object) == groups.end()) {
        groups.push_back(f.object);
      }
    }
    for (const std::string& g : groups) {
      const std::string place = Lookup(m, g, "meets_at");
      if (place.empty()) continue;
      fixed.push_back({hour(config_.group_meeting_hour),
                       hour(config_.group_meeting_hour) + absl::Minutes(90),
                       absl::StrCat("meet the ", g), place});
    }
    return Merge(std::move(base), std::move(fixed));
  }

  /// An organiser goes round the places it knows, from now until its gathering starts, to
  /// invite whoever it meets there.
  std::vector<Activity> InvitationRounds(const Character& c, const Memories& m, absl::Time now,
                                         absl::TimeZone zone) const {
    std::vector<std::string> places;
    for (const KnownFact& f : m.knowledge) {
      if (f.predicate == "located_at" &&
          std::find(places.begin(), places.end(), f.subject) == places.end()) {
        places.push_back(f.subject);
      }
    }
    std::vector<Activity> rounds;
    for (const KnownFact& f : m.knowledge) {
      if (f.subject != c.name || f.predicate != "organizes" || places.empty()) continue;
      std::optional<Gathering> g = Details(m, f.object);
      if (!g) continue;
      const std::optional<absl::Time> start = At(g->start, now, zone);
      if (!start) continue;
      size_t next = 0;
      for (absl::Time t = now; t + config_.invitation_visit <= *start;
           t += config_.invitation_visit) {
        rounds.push_back({t, t + config_.invitation_visit,
                          absl::StrCat("invite people to the ", g->name),
                          places[next++ % places.size()]});
      }
      break;
    }
    return rounds;
  }

  /// The day planned again from now: what has ended dropped, what is under way from now.
  std::vector<Activity> RestOfDay(const ReactionRequest& r) const {
    std::vector<Activity> rest;
    for (Activity a : PlanDay(r.character, r.memories, r.now, r.zone, r.held)) {
      if (a.end <= r.now) continue;
      a.start = std::max(a.start, r.now);
      rest.push_back(std::move(a));
    }
    return rest;
  }

  /// An agent with errands visits a store for each item it still has to buy, 20 minutes each,
  /// then waits at the place the items go to until they are due.
  std::vector<Activity> ErrandRounds(const Character& c, const Memories& m, absl::Time now,
                                     absl::TimeZone zone,
                                     const std::vector<std::string>& held = {}) const {
    std::vector<Activity> day;
    absl::Time t = now;
    const std::vector<Errand> errands = ErrandsOf(m.knowledge, c.name);
    for (const Errand& e : errands) {
      if (KnowsValue(m, c.name, "bought", e.item) ||
          std::find(held.begin(), held.end(), e.item) != held.end()) {
        continue;
      }
      const std::string store = StoreFor(m.knowledge, e.item);
      if (store.empty()) continue;  // no store it knows may sell it
      day.push_back({t, t + config_.errand_visit, absl::StrCat("buy ", e.item), store});
      t += config_.errand_visit;
    }
    if (!errands.empty() && !errands.front().place.empty()) {
      const std::optional<absl::Time> due = At(errands.front().due, now, zone);
      const absl::Time end = due && *due > t ? *due : t + config_.errand_visit;
      day.push_back({t, end, absl::StrCat("bring the items to ", errands.front().place),
                     errands.front().place});
    }
    return day;
  }

  /// Buy an errand's item in the store it is planned at, put down what it brought where it
  /// goes, or hand a member of the group it leads an errand.
  std::optional<Reaction> ErrandReaction(const ReactionRequest& r) const {
    const std::string& self = r.character.name;
    const auto holds = [&](const std::string& item) {
      return std::find(r.held.begin(), r.held.end(), item) != r.held.end();
    };
    for (const Errand& e : ErrandsOf(r.memories.knowledge, self)) {
      if (!r.place.empty() && r.place == e.place && holds(e.item)) {
        return Reaction{ReactionKind::kInteract,
                        absl::StrCat("bring ", e.item, " to ", e.place),
                        {},
                        "put",
                        e.item};
      }
      const bool planned_here =
          std::any_of(r.remaining.begin(), r.remaining.end(), [&](const Activity& a) {
            return a.place == r.place && a.description == absl::StrCat("buy ", e.item);
          });
      if (!r.place.empty() && planned_here && !holds(e.item) &&
          !KnowsValue(r.memories, self, "bought", e.item) &&
          !KnowsValue(r.memories, r.place, "lacks", e.item)) {
        return Reaction{ReactionKind::kInteract,
                        absl::StrCat("buy ", e.item, " for the errand"),
                        {},
                        "buy",
                        e.item};
      }
    }
    for (const std::string& other : r.agents_in_view) {
      if (std::optional<Errand> e = ErrandFor(r.memories.knowledge, self, other)) {
        return Reaction{ReactionKind::kConverse,
                        absl::StrCat("ask ", other, " to buy ", e->item),
                        {},
                        "",
                        other};
      }
    }
    // Errands the rest of the schedule lacks (one just taken on, a store that lacked the item).
    std::vector<Activity> rounds = ErrandRounds(r.character, r.memories, r.now, r.zone, r.held);
    if (!rounds.empty()) {
      // Planned means planned no later than now: an item bought moves the next step forward.
      const Activity& next = rounds.front();
      const bool planned =
          std::any_of(r.remaining.begin(), r.remaining.end(), [&](const Activity& a) {
            return a.place == next.place && a.description == next.description &&
                   a.start <= next.start + absl::Minutes(1);
          });
      if (!planned) {
        return Reaction{ReactionKind::kReviseSchedule,
                        absl::StrCat("errand: ", next.description, " at ", next.place),
                        RestOfDay(r), "", ""};
      }
    }
    return std::nullopt;
  }

  /// The fixed activities (the earlier of two that overlap wins) and what remains of the base
  /// ones around them, in order.
  static std::vector<Activity> Merge(std::vector<Activity> base, std::vector<Activity> fixed) {
    std::stable_sort(fixed.begin(), fixed.end(),
                     [](const Activity& a, const Activity& b) { return a.start < b.start; });
    std::vector<Activity> kept;
    for (Activity& f : fixed) {
      if (kept.empty() || f.start >= kept.back().end) kept.push_back(std::move(f));
    }
    std::vector<Activity> day = kept;
    for (const Activity& b : base) {
      std::vector<Activity> pieces = {b};
      for (const Activity& k : kept) {
        std::vector<Activity> next;
        for (const Activity& p : pieces) {
          if (k.end <= p.start || k.start >= p.end) {
            next.push_back(p);
            continue;
          }
          if (p.start < k.start) next.push_back({p.start, k.start, p.description, p.place});
          if (k.end < p.end) next.push_back({k.end, p.end, p.description, p.place});
        }
        pieces = std::move(next);
      }
      for (Activity& p : pieces) {
        if (p.end - p.start >= absl::Minutes(15)) day.push_back(std::move(p));
      }
    }
    std::sort(day.begin(), day.end(),
              [](const Activity& a, const Activity& b) { return a.start < b.start; });
    return day;
  }

  /// A gathering this agent organises that, as far as it recalls, `partner` is not invited to.
  static std::optional<Gathering> Uninvited(const Memories& m, const std::string& self,
                                            const std::string& partner) {
    for (const KnownFact& f : m.knowledge) {
      if (f.subject != self || f.predicate != "organizes") continue;
      if (Knows(m, partner, "invited_to", f.object) || Knows(m, partner, "attends", f.object) ||
          Knows(m, partner, "declines", f.object)) {
        continue;
      }
      if (std::optional<Gathering> g = Details(m, f.object)) return g;
    }
    return std::nullopt;
  }

  /// Whether the rest of the schedule has a commitment during the gathering: work, a group
  /// meeting or another gathering (time at home and free time give way).
  bool Busy(const Gathering& g, const UtteranceRequest& r) const {
    const std::optional<absl::Time> start = At(g.start, r.now, r.zone);
    if (!start) return true;
    const absl::Time end = *start + config_.gathering_length;
    return std::any_of(r.remaining.begin(), r.remaining.end(), [&](const Activity& a) {
      const bool commitment = absl::StartsWith(a.description, "work at ") ||
                              absl::StartsWith(a.description, "meet the ") ||
                              absl::StartsWith(a.description, "attend the ");
      return a.start < end && *start < a.end && commitment &&
             !absl::StartsWith(a.description, "attend the " + g.name);
    });
  }

  static bool Said(const std::vector<ConversationLine>& lines, const std::string& who,
                   const std::string& text) {
    return std::any_of(lines.begin(), lines.end(), [&](const ConversationLine& l) {
      return l.speaker == who && l.text == text;
    });
  }

  const RulesConfig config_;
  mutable std::mutex mu_;
  BackboneStats stats_;
};

}  // namespace

std::unique_ptr<Backbone> MakeRulesBackbone(const RulesConfig& config) {
  return std::make_unique<RulesBackbone>(config);
}

}  // namespace ella::agent
