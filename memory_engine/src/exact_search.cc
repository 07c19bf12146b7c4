#include "exact_search.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <unordered_map>

#include "criteria.h"

namespace ella::engine {
namespace {

/// Margin on score bounds for the rounding of their own arithmetic.
constexpr double kScoreSlack = 1e-12;

float FloatDown(double v) {
  const float f = static_cast<float>(v);
  return static_cast<double>(f) <= v ? f : std::nextafter(f, -INFINITY);
}
float FloatUp(double v) {
  const float f = static_cast<float>(v);
  return static_cast<double>(f) >= v ? f : std::nextafter(f, INFINITY);
}

/// The candidates found in one chunk, with exact proximity and recency and level-1 relevance
/// brackets.
struct Part {
  std::vector<uint32_t> slot;
  std::vector<double> proximity, recency;
  std::vector<float> lo, hi;  ///< relevance brackets (lo == hi when known exactly)
  criteria::Extremes proximity_range, recency_range;
  float max_lo = -INFINITY, min_hi = INFINITY;
  // Kernel scratch.
  std::vector<uint32_t> rows, owners;
  std::vector<int32_t> dots;
  std::vector<double> lo_sum, hi_sum;
  std::vector<uint8_t> shared;
  // Threshold scratch.
  std::vector<double> best_lows;

  void Clear() {
    slot.clear();
    proximity.clear();
    recency.clear();
    lo.clear();
    hi.clear();
    proximity_range = {};
    recency_range = {};
    max_lo = -INFINITY;
    min_hi = INFINITY;
  }
};

std::vector<Part>& ThreadParts() {
  thread_local std::vector<Part> parts;
  return parts;
}

/// A candidate: its chunk (= part) and position within the part.
struct Ref {
  uint32_t part = 0;
  uint32_t pos = 0;
  uint64_t Key() const { return (uint64_t{part} << 32) | pos; }
};

/// What refinement learned about a candidate's relevance.
struct Refined {
  int level = 1;  ///< 2: level-2 bracket, 3: exact
  double lo = 0.0, hi = 0.0;
};

class Search {
 public:
  Search(const EventIndex& index, const IndexQuery& query, const FullVectorReader& read,
         SearchPool* pool)
      : index_(index),
        q_(query),
        read_(read),
        pool_(pool),
        parts_(ThreadParts()),
        num_parts_(static_cast<uint32_t>(index.chunk_count())),
        combination_(criteria::Combination::Of(
            query.params, query.location.has_value(),
            !query.text_embedding.empty() || !query.image_embedding.empty())) {
    if (!q_.text_embedding.empty()) text_.emplace(index.text_layout(), q_.text_embedding);
    if (!q_.image_embedding.empty()) image_.emplace(index.image_layout(), q_.image_embedding);
  }

  absl::StatusOr<Ranking> Run(SearchStats* stats);

 private:
  void ScanChunk(size_t c);
  void Level1(Part& part, const EventIndex::Codes& codes,
              const std::vector<uint32_t>& rows_of, const CodeQuery& query,
              const CodeLayout& layout);
  Refined& RefineLevel2(Ref ref);
  absl::StatusOr<double> RefineExact(Ref ref);
  absl::Status FindRelevanceExtremes();
  /// Score bracket of a candidate from its current relevance bracket.
  std::pair<double, double> ScoreBounds(const Part& part, uint32_t pos, double rel_lo,
                                        double rel_hi) const;
  double RelevanceNormalized(double rel) const;
  template <typename Fn>
  void ForEachPart(Fn&& fn) {
    pool_->ParallelFor(num_parts_, [&](size_t i) { fn(parts_[i], i); });
  }

  const EventIndex& index_;
  const IndexQuery& q_;
  const FullVectorReader& read_;
  SearchPool* pool_;
  std::vector<Part>& parts_;
  uint32_t num_parts_;
  criteria::Combination combination_;
  std::optional<CodeQuery> text_, image_;
  criteria::Ranges ranges_;
  std::unordered_map<uint64_t, Refined> refined_;
  std::unordered_map<uint64_t, double> exact_;
  uint64_t level2_count_ = 0;
};

void Search::Level1(Part& part, const EventIndex::Codes& codes,
                    const std::vector<uint32_t>& rows_of, const CodeQuery& query,
                    const CodeLayout& layout) {
  part.rows.clear();
  part.owners.clear();
  for (uint32_t j = 0; j < part.slot.size(); ++j) {
    const uint32_t row = rows_of[part.slot[j]];
    if (row == EventIndex::kNoRow) continue;
    part.rows.push_back(row);
    part.owners.push_back(j);
  }
  part.dots.resize(part.rows.size());
  kernels::NibbleDotBatch()(codes.nibbles.data(), layout.nibble_bytes(), part.rows.data(),
                            part.rows.size(), query.quantized.data(), layout.padded_dim,
                            part.dots.data());
  for (size_t r = 0; r < part.rows.size(); ++r) {
    const Bounds b = Level1Bounds(query, codes.params[part.rows[r]], part.dots[r]);
    const uint32_t j = part.owners[r];
    part.lo_sum[j] += b.lo;
    part.hi_sum[j] += b.hi;
    ++part.shared[j];
  }
}

void Search::ScanChunk(size_t c) {
  const EventIndex::Chunk& chunk = index_.chunk(c);
  Part& part = parts_[c];
  part.Clear();
  const RetrievalParams& p = q_.params;
  for (uint32_t s = 0; s < chunk.size(); ++s) {
    if (!(chunk.flags[s] & EventIndex::kLive) || !EventIndex::Matches(q_.filter, chunk, s)) {
      continue;
    }
    part.slot.push_back(s);
    if (combination_.proximity_used) {
      const double prox = (chunk.flags[s] & EventIndex::kHasLocation)
                              ? criteria::Proximity(*q_.location,
                                                    Vec3{chunk.x[s], chunk.y[s], chunk.z[s]},
                                                    p.epsilon_m)
                              : 0.0;
      part.proximity.push_back(prox);
      part.proximity_range.Add(prox);
    }
    const double rec = criteria::Recency(q_.time, chunk.last_accessed_at[s], p.recency_decay_per_hour);
    part.recency.push_back(rec);
    part.recency_range.Add(rec);
  }
  const size_t n = part.slot.size();
  part.lo.assign(n, 0.0f);
  part.hi.assign(n, 0.0f);
  if (!combination_.relevance_used || n == 0) return;
  part.lo_sum.assign(n, 0.0);
  part.hi_sum.assign(n, 0.0);
  part.shared.assign(n, 0);
  if (text_) Level1(part, chunk.text, chunk.text_row, *text_, index_.text_layout());
  if (image_) Level1(part, chunk.image, chunk.image_row, *image_, index_.image_layout());
  for (size_t j = 0; j < n; ++j) {
    if (part.shared[j] == 0) continue;  // no modality in common: relevance is exactly 0
    part.lo[j] = FloatDown(part.lo_sum[j] / part.shared[j]);
    part.hi[j] = FloatUp(part.hi_sum[j] / part.shared[j]);
  }
  for (size_t j = 0; j < n; ++j) {
    part.max_lo = std::max(part.max_lo, part.lo[j]);
    part.min_hi = std::min(part.min_hi, part.hi[j]);
  }
}

Refined& Search::RefineLevel2(Ref ref) {
  Part& part = parts_[ref.part];
  Refined& r = refined_[ref.Key()];
  if (r.level >= 2) return r;
  const EventIndex::Chunk& chunk = index_.chunk(ref.part);
  const uint32_t s = part.slot[ref.pos];
  double lo = 0.0, hi = 0.0;
  int shared = 0;
  const auto add = [&](const std::optional<CodeQuery>& query, const EventIndex::Codes& codes,
                       uint32_t row, const CodeLayout& layout) {
    if (!query || row == EventIndex::kNoRow) return;
    const Bounds b = Level2Bounds(*query, codes.params[row],
                                  codes.nibbles.data() + row * layout.nibble_bytes(),
                                  codes.residual.data() + row * layout.residual_bytes());
    lo += b.lo;
    hi += b.hi;
    ++shared;
  };
  add(text_, chunk.text, chunk.text_row[s], index_.text_layout());
  add(image_, chunk.image, chunk.image_row[s], index_.image_layout());
  r.level = 2;
  if (shared > 0) {
    // Both brackets hold, so their intersection does.
    r.lo = std::max<double>(part.lo[ref.pos], lo / shared);
    r.hi = std::min<double>(part.hi[ref.pos], hi / shared);
  }
  part.lo[ref.pos] = FloatDown(r.lo);
  part.hi[ref.pos] = FloatUp(r.hi);
  ++level2_count_;
  return r;
}

absl::StatusOr<double> Search::RefineExact(Ref ref) {
  if (const auto it = exact_.find(ref.Key()); it != exact_.end()) return it->second;
  Part& part = parts_[ref.part];
  const EventIndex::Chunk& chunk = index_.chunk(ref.part);
  const uint32_t s = part.slot[ref.pos];
  const bool text = text_ && chunk.text_row[s] != EventIndex::kNoRow;
  const bool image = image_ && chunk.image_row[s] != EventIndex::kNoRow;
  double value = 0.0;
  if (text || image) {
    std::vector<float> t, i;
    if (absl::Status st = read_(chunk.ids[s], text, image, t, i); !st.ok()) return st;
    value = criteria::Relevance(q_.text_embedding, t, q_.image_embedding, i);
  }
  exact_.emplace(ref.Key(), value);
  Refined& r = refined_[ref.Key()];
  r.level = 3;
  r.lo = r.hi = value;
  part.lo[ref.pos] = FloatDown(value);
  part.hi[ref.pos] = FloatUp(value);
  return value;
}

absl::Status Search::FindRelevanceExtremes() {
  // For each extreme: everything whose bracket reaches past the best bound found so far may
  // hold it; narrow those to level 2, keep those still reaching, and compute them exactly.
  for (const bool want_max : {true, false}) {
    double bound = want_max ? -INFINITY : INFINITY;
    for (size_t pi = 0; pi < num_parts_; ++pi) {
      const Part& part = parts_[pi];
      bound = want_max ? std::max<double>(bound, part.max_lo) : std::min<double>(bound, part.min_hi);
    }
    std::vector<Ref> reach;
    for (uint32_t pi = 0; pi < num_parts_; ++pi) {
      const Part& part = parts_[pi];
      for (uint32_t j = 0; j < part.slot.size(); ++j) {
        if (want_max ? part.hi[j] >= bound : part.lo[j] <= bound) reach.push_back({pi, j});
      }
    }
    for (Ref ref : reach) {
      const Refined& r = RefineLevel2(ref);
      bound = want_max ? std::max(bound, r.lo) : std::min(bound, r.hi);
    }
    double extreme = want_max ? -INFINITY : INFINITY;
    for (Ref ref : reach) {
      const Refined& r = refined_[ref.Key()];
      if (want_max ? r.hi < bound : r.lo > bound) continue;
      absl::StatusOr<double> exact = RefineExact(ref);
      if (!exact.ok()) return exact.status();
      extreme = want_max ? std::max(extreme, *exact) : std::min(extreme, *exact);
    }
    (want_max ? ranges_.relevance.max : ranges_.relevance.min) = extreme;
  }
  return absl::OkStatus();
}

double Search::RelevanceNormalized(double rel) const {
  const criteria::Extremes& r = ranges_.relevance;
  if (r.max == r.min) return 0.5;
  return std::clamp((rel - r.min) / (r.max - r.min), 0.0, 1.0);
}

std::pair<double, double> Search::ScoreBounds(const Part& part, uint32_t pos, double rel_lo,
                                              double rel_hi) const {
  const RetrievalParams& p = q_.params;
  const double prox =
      combination_.proximity_used ? ranges_.proximity.Normalize(part.proximity[pos]) : 0.0;
  const double rec = ranges_.recency.Normalize(part.recency[pos]);
  if (!combination_.relevance_used) {
    const double s = criteria::Score(p, combination_, prox, 0.0, rec);
    return {s - kScoreSlack, s + kScoreSlack};
  }
  return {criteria::Score(p, combination_, prox, RelevanceNormalized(rel_lo), rec) - kScoreSlack,
          criteria::Score(p, combination_, prox, RelevanceNormalized(rel_hi), rec) + kScoreSlack};
}

/// The k-th largest of the values pushed.
class KthLargest {
 public:
  explicit KthLargest(size_t k) : k_(k) {}
  void Push(double v) {
    if (heap_.size() < k_) {
      heap_.push(v);
    } else if (v > heap_.top()) {
      heap_.pop();
      heap_.push(v);
    }
  }
  /// -infinity while fewer than k values were pushed.
  double Value() const { return heap_.size() < k_ ? -INFINITY : heap_.top(); }

 private:
  size_t k_;
  std::priority_queue<double, std::vector<double>, std::greater<>> heap_;
};

absl::StatusOr<Ranking> Search::Run(SearchStats* stats) {
  const RetrievalParams& p = q_.params;
  if (!(combination_.weight_sum > 0.0)) {
    return absl::InvalidArgumentError("weights: every criterion present in the query has weight 0");
  }
  Ranking ranking;
  ranking.proximity_used = combination_.proximity_used;
  ranking.relevance_used = combination_.relevance_used;
  if (q_.filter.matches_nothing) return ranking;

  // Step 1 and 2: one pass over the chunks (in parallel) gives the candidates, their exact
  // proximity and recency, and level-1 relevance brackets.
  // The thread's scratch may hold more parts, left from a larger agent: only the first
  // num_parts_ belong to this search.
  if (parts_.size() < num_parts_) parts_.resize(num_parts_);
  pool_->ParallelFor(num_parts_, [&](size_t c) { ScanChunk(c); });
  uint64_t candidates = 0;
  for (size_t i = 0; i < num_parts_; ++i) {
    candidates += parts_[i].slot.size();
    ranges_.proximity.Merge(parts_[i].proximity_range);
    ranges_.recency.Merge(parts_[i].recency_range);
  }
  if (stats) stats->candidates = candidates;
  if (candidates == 0) return ranking;

  // Step 3: exact extremes of relevance.
  absl::Status status = absl::OkStatus();
  if (combination_.relevance_used) status = FindRelevanceExtremes();

  std::vector<std::pair<Ref, criteria::Raw>> finalists;
  if (status.ok()) {
    // Step 4 and 5: the k-th best lower score bound L; everything whose upper bound reaches L
    // survives. Narrow the survivors, recompute L, and score what still reaches it exactly.
    const size_t k = q_.top_k;
    std::vector<KthLargest> local(num_parts_, KthLargest(k));
    ForEachPart([&](Part& part, size_t pi) {
      for (uint32_t j = 0; j < part.slot.size(); ++j) {
        local[pi].Push(ScoreBounds(part, j, part.lo[j], part.hi[j]).first);
      }
    });
    // Merge the local thresholds: the k-th largest over all is at least each local one, and the
    // survivors collected against the largest local value still include the whole top k.
    double threshold = -INFINITY;
    for (const KthLargest& l : local) threshold = std::max(threshold, l.Value());
    std::vector<Ref> survivors;
    for (uint32_t pi = 0; pi < num_parts_; ++pi) {
      const Part& part = parts_[pi];
      for (uint32_t j = 0; j < part.slot.size(); ++j) {
        if (ScoreBounds(part, j, part.lo[j], part.hi[j]).second >= threshold) {
          survivors.push_back({pi, j});
        }
      }
    }
    KthLargest narrowed(k);
    std::vector<std::pair<double, double>> bounds(survivors.size());
    for (size_t i = 0; i < survivors.size(); ++i) {
      const Ref ref = survivors[i];
      const Part& part = parts_[ref.part];
      double lo = part.lo[ref.pos], hi = part.hi[ref.pos];
      if (combination_.relevance_used) {
        const Refined& r = RefineLevel2(ref);
        lo = r.lo;
        hi = r.hi;
      }
      bounds[i] = ScoreBounds(part, ref.pos, lo, hi);
      narrowed.Push(bounds[i].first);
    }
    const double threshold2 = std::max(threshold, narrowed.Value());
    for (size_t i = 0; i < survivors.size() && status.ok(); ++i) {
      if (bounds[i].second < threshold2) continue;
      const Ref ref = survivors[i];
      const Part& part = parts_[ref.part];
      criteria::Raw raw;
      if (combination_.proximity_used) raw.proximity = part.proximity[ref.pos];
      raw.recency = part.recency[ref.pos];
      if (combination_.relevance_used) {
        absl::StatusOr<double> exact = RefineExact(ref);
        if (!exact.ok()) {
          status = exact.status();
          break;
        }
        raw.relevance = *exact;
      }
      finalists.push_back({ref, raw});
    }
  }
  if (!status.ok()) return status;

  std::vector<std::pair<double, size_t>> scored(finalists.size());
  std::vector<uint64_t> ids(finalists.size());
  for (size_t i = 0; i < finalists.size(); ++i) {
    const auto& [ref, raw] = finalists[i];
    ids[i] = index_.chunk(ref.part).ids[parts_[ref.part].slot[ref.pos]];
    scored[i] = {criteria::ScoreOf(p, combination_, ranges_, raw), i};
  }
  const size_t k = std::min<size_t>(q_.top_k, scored.size());
  std::partial_sort(scored.begin(), scored.begin() + static_cast<ptrdiff_t>(k), scored.end(),
                    [&](const auto& a, const auto& b) {
                      return criteria::Better(a.first, ids[a.second], b.first, ids[b.second]);
                    });
  for (size_t r = 0; r < k; ++r) {
    const size_t i = scored[r].second;
    ranking.top.push_back(RankedCandidate{
        0, criteria::MakeScored(ids[i], p, combination_, ranges_, finalists[i].second)});
  }
  if (stats) {
    stats->level2 = level2_count_;
    stats->exact = exact_.size();
  }
  return ranking;
}

}  // namespace

absl::StatusOr<Ranking> SearchExact(const EventIndex& index, const IndexQuery& query,
                                    const FullVectorReader& read_vectors, SearchPool* pool,
                                    SearchStats* stats) {
  Search search(index, query, read_vectors, pool);
  return search.Run(stats);
}

}  // namespace ella::engine
