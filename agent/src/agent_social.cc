// Reactions and conversations: what the agent says and does about others.
#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "agent_impl.h"
#include "memory_views.h"

namespace ella::agent {
namespace {

const absl::TimeZone kClock = absl::UTCTimeZone();
/// Someone just talked to is not approached again this soon.
constexpr absl::Duration kTalkAgainAfter = absl::Minutes(10);
/// Speech reaches those this close (the simulator allows 50 m).
constexpr double kSpeechRangeM = 20;

sim::v1::Action InteractAction(const Reaction& r, const sim::v1::Observation& o) {
  sim::v1::Action a;
  if (r.action == "enter") {
    a.mutable_enter()->set_place(r.target);
  } else if (r.action == "pick" || r.action == "buy") {
    uint32_t hand = 0;
    for (const sim::v1::HeldObject& held : o.held_objects()) {
      if (held.hand() == 0 && !held.name().empty()) hand = 1;
    }
    a.mutable_pick()->set_hand(hand);
    a.mutable_pick()->set_item(r.target);
  } else if (r.action == "put") {
    uint32_t hand = 0;
    for (const sim::v1::HeldObject& held : o.held_objects()) {
      if (!held.name().empty() && (r.target.empty() || held.name() == r.target)) hand = held.hand();
    }
    a.mutable_put()->set_hand(hand);
  } else {
    a.mutable_wait();
  }
  return a;
}

}  // namespace

sim::v1::Action Agent::Impl::Say(const std::string& text) {
  sim::v1::Action a;
  a.mutable_converse()->set_message(text.substr(0, 2000));
  a.mutable_converse()->set_range_m(kSpeechRangeM);
  return a;
}

std::optional<sim::v1::Action> Agent::Impl::Listen(absl::Time now, StepTiming& timing) {
  const std::string& self = config_.name;
  bool replied_to = false;
  for (const sim::v1::SpeechEvent& heard : observation_.events()) {
    if (heard.speaker() == self) continue;
    std::string text;
    if (conversation_ && heard.speaker() == conversation_->partner) {
      text = heard.content();
      if (std::string opening; OpensWith(self, text, &opening)) text = opening;
    } else if (!conversation_ && OpensWith(self, heard.content(), &text)) {
      conversation_ = Conversation{heard.speaker(), {}, now, 0, false};
      navigator_.Clear();  // stop and talk; the walk is planned again afterwards
      spdlog::info("{}: {} starts a conversation", self, heard.speaker());
    } else {
      continue;
    }
    conversation_->lines.push_back({heard.speaker(), text});
    conversation_->silent_steps = 0;
    replied_to = true;
  }
  if (!conversation_) return std::nullopt;
  if (!replied_to) {
    if (++conversation_->silent_steps >= config_.silence_steps) EndConversation(now, timing);
    return std::nullopt;
  }
  absl::StatusOr<Memories> memories;
  {
    StopWatch watch(&timing.memory);
    memories = recall_->For(conversation_->lines.back().text, now, Position());
  }
  absl::StatusOr<Utterance> said;
  if (memories.ok()) {
    StopWatch watch(&timing.decision);
    said =
        backbone_->Utter({character_, now, kClock, observation_.current_place(),
                          conversation_->partner, *memories, conversation_->lines, Remaining(now)});
  } else {
    said = memories.status();
  }
  if (!said.ok()) {
    spdlog::warn("{}: no reply to {} ({}); ending the conversation", self, conversation_->partner,
                 said.status().ToString());
    EndConversation(now, timing);
    return std::nullopt;
  }
  conversation_->lines.push_back({self, said->text});
  const sim::v1::Action line = Say(said->text);
  if (said->ends_conversation) EndConversation(now, timing);
  return line;
}

std::optional<sim::v1::Action> Agent::Impl::MaybeReact(absl::Time now, bool news,
                                                       const FramePerception& view,
                                                       StepTiming& timing) {
  if (!news && now - last_reaction_ < config_.react_interval) return std::nullopt;
  last_reaction_ = now;
  absl::StatusOr<Memories> memories;
  {
    StopWatch watch(&timing.memory);
    memories = recall_->For("Important things to react to.", now, Position());
  }
  if (!memories.ok()) {
    spdlog::warn("{}: nothing recalled to react to ({})", config_.name,
                 memories.status().ToString());
    return std::nullopt;
  }
  std::vector<std::string> agents;
  for (const std::string& a : view.agents_in_view) {
    auto it = last_talked_.find(a);
    if (it == last_talked_.end() || now - it->second >= kTalkAgainAfter) agents.push_back(a);
  }
  Reaction reaction;
  {
    StopWatch watch(&timing.decision);
    std::vector<std::string> held;
    for (const sim::v1::HeldObject& h : observation_.held_objects()) {
      if (!h.name().empty()) held.push_back(h.name());
    }
    reaction = backbone_->React({character_, now, kClock, observation_.current_place(), *memories,
                                 Remaining(now), agents, view.objects_in_view, held});
  }
  ++stats_.reactions;
  switch (reaction.kind) {
    case ReactionKind::kNothing:
      return std::nullopt;
    case ReactionKind::kReviseSchedule:
      spdlog::info("{}: revises the schedule: {}", config_.name, reaction.reason);
      {
        StopWatch watch(&timing.memory);
        Replan(reaction.revised, now);
      }
      navigator_.Clear();
      return std::nullopt;
    case ReactionKind::kInteract:
      spdlog::info("{}: {} {}: {}", config_.name, reaction.action, reaction.target,
                   reaction.reason);
      interaction_ = Interaction{reaction.action, reaction.target, observation_.current_place()};
      return InteractAction(reaction, observation_);
    case ReactionKind::kConverse:
      break;
  }
  if (std::find(agents.begin(), agents.end(), reaction.target) == agents.end()) {
    spdlog::info("{}: wanted to talk with {}, who is not in view", config_.name, reaction.target);
    return std::nullopt;
  }
  {
    StopWatch watch(&timing.memory);
    memories =
        recall_->For(absl::StrCat("Things to chat about with ", reaction.target), now, Position());
  }
  if (!memories.ok()) return std::nullopt;
  absl::StatusOr<Utterance> opening;
  {
    StopWatch watch(&timing.decision);
    opening = backbone_->Utter({character_,
                                now,
                                kClock,
                                observation_.current_place(),
                                reaction.target,
                                *memories,
                                {},
                                Remaining(now)});
  }
  if (!opening.ok()) {
    spdlog::warn("{}: nothing to say to {} ({})", config_.name, reaction.target,
                 opening.status().ToString());
    return std::nullopt;
  }
  spdlog::info("{}: talks to {}: {}", config_.name, reaction.target, reaction.reason);
  conversation_ = Conversation{reaction.target, {{config_.name, opening->text}}, now, 0, false};
  navigator_.Clear();
  return Say(OpeningLine(reaction.target, opening->text));
}

void Agent::Impl::EndConversation(absl::Time now, StepTiming& timing) {
  Conversation c = *std::move(conversation_);
  conversation_.reset();
  last_talked_[c.partner] = now;
  last_reaction_ = absl::InfinitePast();  // what was said is news: react to it next step
  if (c.lines.size() < 2) {
    spdlog::info("{}: {} did not answer", config_.name, c.partner);
    return;
  }
  const std::vector<std::string> participants = {config_.name, c.partner};
  absl::StatusOr<std::string> summary;
  {
    StopWatch watch(&timing.decision);
    summary = backbone_->Summarize({character_, now, kClock, {c.partner}, c.lines});
  }
  if (!summary.ok()) {
    spdlog::warn("{}: no summary of the talk with {} ({})", config_.name, c.partner,
                 summary.status().ToString());
    return;
  }
  ++stats_.conversations;
  std::vector<v1::Event> stored;
  {
    StopWatch watch(&timing.decision);
    stored = recall_->Stored(
        {writer_->ConversationEvent(*summary, participants, observation_, now)}, now);
  }
  uint64_t event_id = 0;
  if (!stored.empty()) {
    StopWatch watch(&timing.memory);
    v1::AddEventsRequest request;
    request.set_agent_id(config_.name);
    *request.add_events() = stored.front();
    ++stats_.events_written;
    absl::StatusOr<v1::AddEventsResponse> added =
        memory_.Call("AddEvents", &client::MemoryClient::AddEvents, request);
    if (added.ok() && added->event_ids_size() > 0) {
      event_id = added->event_ids(0);
    } else {
      memory_.Write("AddEvents", [this, request] { return client_.AddEvents(request).status(); });
    }
  }
  if (!recall_->writes_knowledge()) {
    spdlog::info("{}: talked with {} ({} lines)", config_.name, c.partner, c.lines.size());
    return;
  }
  absl::StatusOr<std::vector<ExtractedFact>> facts;
  {
    StopWatch watch(&timing.decision);
    facts = backbone_->ExtractKnowledge({character_, now, kClock, *summary});
  }
  if (!facts.ok()) {
    spdlog::warn("{}: no facts from the talk with {} ({})", config_.name, c.partner,
                 facts.status().ToString());
    return;
  }
  for (const ExtractedFact& f : *facts) {
    PlaceLocation p{f.subject, 0, 0};
    if (f.predicate == kLocatedAt && ParseLocationValue(f.value, &p.x, &p.y)) {
      places_[p.name] = p;
      unknown_places_.erase(p.name);
    }
  }
  spdlog::info("{}: talked with {} ({} lines); learned {} facts", config_.name, c.partner,
               c.lines.size(), facts->size());
  if (facts->empty()) return;
  v1::AddKnowledgeRequest write = KnowledgeWriteOf(config_.name, *facts, event_id, now);
  StopWatch watch(&timing.memory);
  memory_.Write("AddKnowledge", [this, write] { return client_.AddKnowledge(write).status(); });
}

}  // namespace ella::agent
