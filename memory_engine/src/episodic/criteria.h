#pragma once

// The three criteria of DESIGN section 5 and their combination, as inline functions shared by
// the reference scorer and the fast exact search: both must produce bit-identical scores, so
// there is exactly one place where the arithmetic is written down.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "absl/status/status.h"
#include "ella/engine/episodic/retrieval.h"

namespace ella::engine::criteria {

/// 1 / (|p_e - p_q| + epsilon) for an event at `e`.
inline double Proximity(const Vec3& q, const Vec3& e, double epsilon_m) {
  const double dx = e.x - q.x;
  const double dy = e.y - q.y;
  const double dz = e.z - q.z;
  return 1.0 / (std::sqrt(dx * dx + dy * dy + dz * dz) + epsilon_m);
}

/// exp(-lambda * hours since last access); an access after t_q counts as just now.
inline double Recency(TimeMicros query_time, TimeMicros last_accessed_at, double decay_per_hour) {
  const double hours =
      std::max<double>(0.0, static_cast<double>(query_time - last_accessed_at)) / kMicrosPerHour;
  const double exponent = -decay_per_hour * hours;
  // exp underflows to exactly +0 below -745.2; skipping the call changes no result.
  return exponent < -746.0 ? 0.0 : std::exp(exponent);
}

/// Mean of the cosines over the modalities both sides have; 0 when they share none.
inline double Relevance(std::span<const float> query_text, std::span<const float> event_text,
                        std::span<const float> query_image, std::span<const float> event_image) {
  double sum = 0.0;
  int shared = 0;
  if (!query_text.empty() && !event_text.empty()) {
    sum += CosineSimilarity(query_text, event_text);
    ++shared;
  }
  if (!query_image.empty() && !event_image.empty()) {
    sum += CosineSimilarity(query_image, event_image);
    ++shared;
  }
  return shared == 0 ? 0.0 : sum / shared;
}

/// Running minimum and maximum of one criterion over the candidates.
struct Extremes {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    min = std::min(min, v);
    max = std::max(max, v);
  }
  void Merge(const Extremes& other) {
    min = std::min(min, other.min);
    max = std::max(max, other.max);
  }
  double Normalize(double v) const { return max == min ? 0.5 : (v - min) / (max - min); }
};

/// Which criteria a query uses and the sum of their weights (the mean's denominator).
struct Combination {
  bool proximity_used = false;
  bool relevance_used = false;
  double weight_sum = 0.0;

  static Combination Of(const RetrievalParams& p, bool proximity_used, bool relevance_used) {
    Combination c{proximity_used, relevance_used, 0.0};
    c.weight_sum = (proximity_used ? p.proximity_weight : 0.0) +
                   (relevance_used ? p.relevance_weight : 0.0) + p.recency_weight;
    return c;
  }

  /// INVALID_ARGUMENT when the mean has nothing to divide by.
  absl::Status Check() const {
    if (weight_sum > 0.0) return absl::OkStatus();
    return absl::InvalidArgumentError("weights: every criterion present in the query has weight 0");
  }
};

/// Step 4: the weighted mean of the normalised criteria present.
inline double Score(const RetrievalParams& p, const Combination& c, double proximity_normalized,
                    double relevance_normalized, double recency_normalized) {
  double total = 0.0;
  if (c.proximity_used) total += p.proximity_weight * proximity_normalized;
  if (c.relevance_used) total += p.relevance_weight * relevance_normalized;
  total += p.recency_weight * recency_normalized;
  return total / c.weight_sum;
}

}  // namespace ella::engine::criteria

namespace ella::engine::criteria {

/// The extremes of the criteria over all candidates: what normalisation needs.
struct Ranges {
  Extremes proximity, relevance, recency;
};

/// A candidate's raw criteria (relevance and proximity ignored when the query lacks them).
struct Raw {
  double proximity = 0.0;
  double relevance = 0.0;
  double recency = 0.0;
};

/// The exact score of a candidate given the extremes over all candidates.
inline double ScoreOf(const RetrievalParams& p, const Combination& c, const Ranges& r,
                      const Raw& raw) {
  return Score(p, c, c.proximity_used ? r.proximity.Normalize(raw.proximity) : 0.0,
               c.relevance_used ? r.relevance.Normalize(raw.relevance) : 0.0,
               r.recency.Normalize(raw.recency));
}

/// The ScoredEvent reported for a candidate (only event_id of the event is set).
inline ScoredEvent MakeScored(uint64_t event_id, const RetrievalParams& p, const Combination& c,
                              const Ranges& r, const Raw& raw) {
  ScoredEvent s;
  s.event.event_id = event_id;
  s.score = ScoreOf(p, c, r, raw);
  if (c.proximity_used) {
    s.proximity = raw.proximity;
    s.proximity_normalized = r.proximity.Normalize(raw.proximity);
  }
  if (c.relevance_used) {
    s.relevance = raw.relevance;
    s.relevance_normalized = r.relevance.Normalize(raw.relevance);
  }
  s.recency = raw.recency;
  s.recency_normalized = r.recency.Normalize(raw.recency);
  return s;
}

/// The ranking order: higher score first, ties to the newer (larger) event id.
inline bool Better(double score_a, uint64_t id_a, double score_b, uint64_t id_b) {
  if (score_a != score_b) return score_a > score_b;
  return id_a > id_b;
}

}  // namespace ella::engine::criteria
