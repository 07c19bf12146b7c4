#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/engine/core/types.h"

namespace ella::engine {

/// Free parameters of the paper's retrieval formula (section 4.2), with their defaults.
struct RetrievalParams {
  /// Proximity is 1 / (distance + epsilon_m). 1 m keeps proximity in (0, 1] and makes everything
  /// within about a body length count as "here".
  static constexpr double kDefaultEpsilonM = 1.0;
  /// Recency is exp(-lambda * hours since last access): the paper's exp(t_e - t_q) in hours.
  static constexpr double kDefaultRecencyDecayPerHour = 1.0;

  double epsilon_m = kDefaultEpsilonM;                          ///< metres, > 0
  double recency_decay_per_hour = kDefaultRecencyDecayPerHour;  ///< lambda, > 0
  double proximity_weight = 1.0;                                ///< >= 0
  double relevance_weight = 1.0;                                ///< >= 0
  double recency_weight = 1.0;                                  ///< >= 0
};

/// Candidates must match every set field; lists match any of their values.
struct EventFilter {
  std::vector<std::string> places;
  TimeRange created;
  std::vector<std::string> kinds;
  std::vector<std::string> names;  ///< the event involves at least one of these names
};

/// How a retrieval is answered.
enum class RetrievalMode {
  kExact,        ///< the reference scorer's exact answer, found with bounded search (default)
  kApproximate,  ///< may miss results for speed; recall is measured by ella-bench
  kReference,    ///< the brute-force reference scorer itself, for verification
};

/// A retrieval query as the engine sees it. Text and image are embedded with the agent's models
/// when their embeddings are not given.
struct RetrievalQuery {
  TimeMicros time = 0;           ///< t_q
  std::optional<Vec3> location;  ///< absent: proximity is left out of the score
  std::string text;              ///< absent text and image: relevance is left out
  std::string image;             ///< encoded PNG or JPEG
  std::vector<float> text_embedding;
  std::vector<float> image_embedding;
  uint32_t top_k = 10;
  RetrievalParams params;
  EventFilter filter;
  bool read_only = false;  ///< do not set last_accessed_at = time on the results
  RetrievalMode mode = RetrievalMode::kExact;
  /// Asked between units of work (chunks of events): a non-OK status stops the search and is
  /// returned, e.g. CANCELLED when the caller went away or DEADLINE_EXCEEDED. Unset: never.
  std::function<absl::Status()> interrupted;
};

/// One ranked event with the components of its score.
struct ScoredEvent {
  Event event;
  double score = 0.0;
  double proximity = 0.0;  ///< raw criteria
  double relevance = 0.0;
  double recency = 0.0;
  double proximity_normalized = 0.0;  ///< min-max normalised over the candidates
  double relevance_normalized = 0.0;
  double recency_normalized = 0.0;
};

struct RetrievalResult {
  std::vector<ScoredEvent> results;  ///< best first
  uint64_t candidates = 0;           ///< events that passed the filter
  bool proximity_used = false;
  bool relevance_used = false;
  uint64_t elapsed_us = 0;
  uint64_t rescored = 0;  ///< candidates re-scored from their full vectors
};

// ---- The reference scorer: DESIGN section 5 by brute force, the baseline of every fast path.

/// What the scorer needs of one candidate event (already filtered). Spans must outlive the call.
struct ScoringCandidate {
  uint64_t event_id = 0;
  TimeMicros last_accessed_at = 0;
  std::optional<Vec3> location;
  std::span<const float> text_embedding;   ///< empty = the event has no text embedding
  std::span<const float> image_embedding;  ///< empty = the event has no image embedding
};

/// The query side after embedding: what the scorer compares candidates with.
struct ScoringQuery {
  TimeMicros time = 0;
  std::optional<Vec3> location;
  std::span<const float> text_embedding;   ///< empty = no text content
  std::span<const float> image_embedding;  ///< empty = no image content
  uint32_t top_k = 10;
  RetrievalParams params;
};

/// The score of candidates[index]; event payloads are filled in by the caller.
struct RankedCandidate {
  size_t index = 0;
  ScoredEvent scored;  ///< scored.event.event_id set; the rest of the event left empty
};

struct Ranking {
  std::vector<RankedCandidate> top;  ///< best first, at most top_k
  bool proximity_used = false;
  bool relevance_used = false;
};

/// Ranks candidates exactly as DESIGN section 5 prescribes:
///   proximity = 1 / (|p_e - p_q| + epsilon)          (0 for an event without a location)
///   relevance = mean of cos(T_e, T_q), cos(I_e, I_q) over the modalities both sides have
///               (0 for an event sharing no modality with the query)
///   recency   = exp(-lambda * max(0, t_q - t_last_access) in hours)
/// each min-max normalised over the candidates (max = min gives 0.5), then the weighted mean of
/// the criteria whose query input is present. Ties go to the newer (larger) event id.
/// Fails with INVALID_ARGUMENT when every criterion present has zero weight.
absl::StatusOr<Ranking> ScoreReference(const ScoringQuery& query,
                                       std::span<const ScoringCandidate> candidates);

/// Cosine similarity; 0 when either vector has zero norm. Sizes must match.
double CosineSimilarity(std::span<const float> a, std::span<const float> b);

}  // namespace ella::engine
