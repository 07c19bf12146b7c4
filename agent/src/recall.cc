#include "recall.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "backbones/rules_phrases.h"
#include "memory_views.h"

namespace ella::agent {
namespace {

constexpr const char* kImportance = "importance";

/// Min-max normalisation to [0, 1] (all equal: all 1), as Generative Agents does.
std::vector<double> Normalised(std::vector<double> v) {
  if (v.empty()) return v;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const double min = *lo, range = *hi - *lo;
  for (double& x : v) x = range > 0 ? (x - min) / range : 1.0;
  return v;
}

}  // namespace

const char* MemoryModeName(MemoryMode mode) {
  switch (mode) {
    case MemoryMode::kElla:
      return "ella";
    case MemoryMode::kGenerativeAgents:
      return "generative-agents";
    case MemoryMode::kCoela:
      return "coela";
  }
  return "?";
}

absl::StatusOr<MemoryMode> ParseMemoryMode(absl::string_view name) {
  for (MemoryMode m : {MemoryMode::kElla, MemoryMode::kGenerativeAgents, MemoryMode::kCoela}) {
    if (name == MemoryModeName(m)) return m;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("memory_mode: \"", name, "\" is not one of ella, generative-agents, coela"));
}

Recall::Recall(std::string agent_id, const Character* character, MemoryPort* memory,
               Backbone* backbone, const RecallConfig& config, std::vector<KnownFact> seed_facts)
    : agent_id_(std::move(agent_id)),
      character_(character),
      memory_(memory),
      backbone_(backbone),
      config_(config),
      seed_facts_(std::move(seed_facts)) {}

absl::StatusOr<Memories> Recall::For(const std::string& prompt, absl::Time now,
                                     const v1::Vec3& location) {
  switch (config_.mode) {
    case MemoryMode::kElla: {
      v1::ContextRequest request;
      request.set_agent_id(agent_id_);
      *request.mutable_time() = TimestampOf(now);
      *request.mutable_location() = location;
      request.set_text(prompt);
      request.set_top_events(config_.top_events);
      request.set_top_items(config_.top_items);
      absl::StatusOr<v1::ContextResponse> context =
          memory_->Call("Context", &client::MemoryClient::Context, request);
      if (!context.ok()) return context.status();
      return MemoriesOf(*context);
    }
    case MemoryMode::kGenerativeAgents:
      return GenerativeAgents(prompt, now);
    case MemoryMode::kCoela:
      return Window();
  }
  return Memories{};
}

absl::StatusOr<Memories> Recall::GenerativeAgents(const std::string& prompt, absl::Time now) {
  v1::RetrieveRequest request;
  request.set_agent_id(agent_id_);
  *request.mutable_time() = TimestampOf(now);
  request.set_text(prompt);
  request.set_top_k(config_.stream_candidates);
  request.mutable_weights()->set_relevance(1);
  request.mutable_weights()->set_recency(1);
  request.set_recency_decay_per_hour(config_.stream_decay_per_hour);
  absl::StatusOr<v1::RetrieveResponse> found =
      memory_->Call("Retrieve", &client::MemoryClient::Retrieve, request);
  if (!found.ok()) return found.status();
  // Generative Agents' score: recency + importance + relevance, each min-max normalised over
  // the candidates.
  std::vector<double> recency, relevance, importance;
  for (const v1::ScoredEvent& e : found->results()) {
    recency.push_back(e.recency());
    relevance.push_back(e.relevance());
    double rated = 1;
    auto it = e.event().attributes().find(kImportance);
    if (it != e.event().attributes().end()) (void)absl::SimpleAtod(it->second, &rated);
    importance.push_back(rated);
  }
  recency = Normalised(recency);
  relevance = Normalised(relevance);
  importance = Normalised(importance);
  std::vector<size_t> order(recency.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto score = [&](size_t i) { return recency[i] + relevance[i] + importance[i]; };
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return score(a) > score(b); });
  Memories m;
  for (size_t i = 0; i < order.size() && i < config_.top_events; ++i) {
    m.events.push_back(RecalledOf(found->results(static_cast<int>(order[i])).event()));
  }
  m.knowledge = seed_facts_;
  return m;
}

Memories Recall::Window() const {
  Memories m;
  m.events.assign(window_.rbegin(), window_.rend());  // newest first, like a retrieval
  m.knowledge = seed_facts_;
  return m;
}

std::vector<v1::Event> Recall::Stored(std::vector<v1::Event> events, absl::Time now) {
  switch (config_.mode) {
    case MemoryMode::kElla:
      return events;
    case MemoryMode::kGenerativeAgents:
      for (v1::Event& e : events) {
        e.clear_image();
        e.clear_location();
        e.clear_place();
        absl::StatusOr<int> rated = backbone_->RateImportance(
            {*character_, now, absl::UTCTimeZone(), e.kind(), e.description()});
        (*e.mutable_attributes())[kImportance] = absl::StrCat(rated.ok() ? *rated : 1);
      }
      return events;
    case MemoryMode::kCoela:
      for (const v1::Event& e : events) {
        if (e.kind() != "observation" && e.kind() != "conversation") continue;
        window_.push_back(RecalledOf(e));
        while (window_.size() > config_.window) window_.pop_front();
      }
      return {};
  }
  return events;
}

std::optional<PlaceLocation> Recall::LocationOf(const std::string& place, absl::Time now) {
  const auto from_facts = [&](const std::vector<KnownFact>& facts) -> std::optional<PlaceLocation> {
    for (const KnownFact& f : facts) {
      PlaceLocation p{place, 0, 0};
      if (f.subject == place && f.predicate == kLocatedAt &&
          ParseLocationValue(f.value, &p.x, &p.y))
        return p;
    }
    return std::nullopt;
  };
  const auto from_texts =
      [&](const std::vector<RecalledEvent>& events) -> std::optional<PlaceLocation> {
    for (const RecalledEvent& e : events) {
      for (const auto& [name, value] : ReadLocations(e.description)) {
        PlaceLocation p{place, 0, 0};
        if (name == place && ParseLocationValue(value, &p.x, &p.y)) return p;
      }
    }
    return std::nullopt;
  };
  if (std::optional<PlaceLocation> seeded = from_facts(seed_facts_)) return seeded;
  const std::string question = absl::StrCat("Where is ", place, "? ", place, " is at");
  switch (config_.mode) {
    case MemoryMode::kElla: {
      v1::HistoryRequest request;
      request.set_agent_id(agent_id_);
      request.set_subject(place);
      request.set_predicate(kLocatedAt);
      absl::StatusOr<v1::HistoryResponse> history =
          memory_->Call("History", &client::MemoryClient::History, request);
      if (!history.ok() || history->items().empty()) return std::nullopt;
      const v1::KnowledgeItem& latest = history->items(history->items_size() - 1);
      PlaceLocation p{place, 0, 0};
      if (ParseLocationValue(latest.object_literal(), &p.x, &p.y)) return p;
      return std::nullopt;
    }
    case MemoryMode::kGenerativeAgents: {
      absl::StatusOr<Memories> m = GenerativeAgents(question, now);
      if (!m.ok()) return std::nullopt;
      return from_texts(m->events);
    }
    case MemoryMode::kCoela:
      return from_texts(Window().events);
  }
  return std::nullopt;
}

}  // namespace ella::agent
