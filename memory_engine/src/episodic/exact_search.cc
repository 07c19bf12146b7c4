#include "episodic/exact_search.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <queue>

#include "absl/synchronization/mutex.h"
#include "ella/base/status_macros.h"
#include "episodic/candidate_kernels.h"
#include "episodic/criteria.h"
#include "index/interruption.h"

namespace ella::engine {
namespace {

/// Margin on score bounds for the rounding of their own arithmetic (scores are in [0, 1]).
constexpr double kScoreSlack = 1e-12;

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

/// The candidates found in one chunk: exact proximity, recency and relevance brackets and, once
/// the extremes are known, score brackets. Kept per thread between queries (no page faults).
struct Part {
  uint32_t n = 0;
  std::vector<uint32_t> slot;
  std::vector<double> proximity;
  std::vector<double> recency_lo, recency_hi;  ///< brackets (candidate_kernels.h)
  std::vector<double> lo, hi;                  ///< relevance brackets (lo == hi when exact)
  std::vector<double> score_lo, score_hi;      ///< score brackets
  /// How far each candidate's relevance bracket was taken: kLevel1 (the scan), kLevel2 (the
  /// codes with the float query) or kExact (lo == hi, from the full vectors).
  std::vector<uint8_t> refined;
  criteria::Extremes proximity_range;
  criteria::Extremes recency_lo_range, recency_hi_range;  ///< of the brackets' ends
  double max_lo = -INFINITY, min_hi = INFINITY;
  // Level-1 scratch, and the positions a selection found.
  std::vector<uint32_t> rows, owners, selected;
  std::vector<int32_t> dots;
  std::vector<uint8_t> shared;

  void Reset(uint32_t capacity) {
    n = 0;
    for (auto* v : {&proximity, &recency_lo, &recency_hi, &lo, &hi, &score_lo, &score_hi}) {
      if (v->size() < capacity) v->resize(capacity);
    }
    if (slot.size() < capacity) slot.resize(capacity);
    if (shared.size() < capacity) shared.resize(capacity);
    if (selected.size() < capacity) selected.resize(capacity);
    if (refined.size() < capacity) refined.resize(capacity);
    proximity_range = {};
    recency_lo_range = {};
    recency_hi_range = {};
    max_lo = -INFINITY;
    min_hi = INFINITY;
  }
};

std::vector<Part>& ThreadParts() {
  thread_local std::vector<Part> parts;
  return parts;
}

enum Refined : uint8_t { kLevel1 = 0, kLevel2 = 1, kExact = 2 };

/// A candidate: its chunk (= part) and position within the part.
struct Ref {
  uint32_t part = 0;
  uint32_t pos = 0;
};

/// Candidates per task when refinement is split across the search threads, and the fewest
/// worth splitting: below that, waking the helpers costs more than the work.
constexpr size_t kRefsPerTask = 256;
constexpr size_t kMinRefsForHelpers = 1024;

/// Normalisation as multiply-adds, for bounds only: (v - min) / (max - min), or 0.5.
struct Linear {
  double offset = 0.0, scale = 0.0, constant = 0.5;
  explicit Linear(const criteria::Extremes& e) {
    if (e.max != e.min) {
      scale = 1.0 / (e.max - e.min);
      offset = -e.min * scale;
      constant = 0.0;
    }
  }
  double operator()(double v) const { return constant + offset + v * scale; }
};

class Search {
 public:
  Search(const EventIndex& index, const IndexQuery& query, const FullVectorReader& read,
         SearchPool* pool) ABSL_SHARED_LOCKS_REQUIRED(index.mutex())
      : index_(index),
        q_(query),
        read_(read),
        pool_(pool),
        parts_(ThreadParts()),
        num_parts_(static_cast<uint32_t>(index.chunk_count())),
        combination_(criteria::Combination::Of(
            query.params, query.location.has_value(),
            !query.text_embedding.empty() || !query.image_embedding.empty())),
        interruption_(query.interrupted) {
    if (!q_.text_embedding.empty()) text_.emplace(index.text_layout(), q_.text_embedding);
    if (!q_.image_embedding.empty()) image_.emplace(index.image_layout(), q_.image_embedding);
  }

  /// The caller holds the index shared (SearchExact).
  absl::StatusOr<Ranking> Run(SearchStats* stats);

 private:
  void ScanChunk(size_t c) ABSL_SHARED_LOCKS_REQUIRED(index_.mutex());
  void Level1(Part& part, const EventIndex::Codes& codes, const std::vector<uint32_t>& rows_of,
              const CodeQuery& query, const CodeLayout& layout);
  /// Narrows a candidate's relevance bracket with level 2 (once). Candidates are independent:
  /// distinct ones may be refined on different threads.
  void RefineLevel2(Ref ref) ABSL_SHARED_LOCKS_REQUIRED(index_.mutex());
  /// The exact relevances from the full vectors (once per candidate), read in batches split
  /// across the search threads.
  absl::Status RefineExact(const std::vector<Ref>& refs) ABSL_SHARED_LOCKS_REQUIRED(index_.mutex());
  void SetExact(Ref ref, double value);
  double ExactRelevance(Ref ref) const { return parts_[ref.part].lo[ref.pos]; }
  absl::Status FindRelevanceExtremes() ABSL_SHARED_LOCKS_REQUIRED(index_.mutex());
  /// The exact extremes of recency: computed for the candidates whose bracket reaches the best
  /// bound of the extreme (a few, unless many share a last access).
  void FindRecencyExtremes() ABSL_SHARED_LOCKS_REQUIRED(index_.mutex());
  double ExactRecency(Ref ref) const ABSL_SHARED_LOCKS_REQUIRED(index_.mutex()) {
    return criteria::Recency(
        q_.time, index_.chunk(ref.part).last_accessed_at[parts_[ref.part].slot[ref.pos]],
        q_.params.recency_decay_per_hour);
  }
  void ScoreBounds(Part& part, uint32_t j) const;
  void ScoreBoundsAll(Part& part) const;
  candidate_kernels::ScoreBoundTerms ScoreTerms() const;
  void ParallelFor(size_t count, const std::function<void(size_t)>& task) {
    if (num_parts_ < kMinChunksForHelpers) {
      for (size_t i = 0; i < count; ++i) task(i);
    } else {
      pool_->ParallelFor(count, task);
    }
  }
  /// The candidates whose `values` are >= bound (at_least) or <= bound, in part order,
  /// collected in parallel.
  std::vector<Ref> Select(std::vector<double> Part::*values, double bound, bool at_least) {
    std::vector<uint32_t> found(num_parts_);
    ForEachPart([&](Part& part, uint32_t pi) {
      found[pi] =
          kernels_.select((part.*values).data(), part.n, bound, at_least, part.selected.data());
    });
    std::vector<Ref> all;
    for (uint32_t pi = 0; pi < num_parts_; ++pi) {
      for (uint32_t i = 0; i < found[pi]; ++i) all.push_back({pi, parts_[pi].selected[i]});
    }
    return all;
  }
  template <typename Fn>
  void ForEachPart(Fn&& fn) {
    ParallelFor(num_parts_, [&](size_t i) { fn(parts_[i], static_cast<uint32_t>(i)); });
  }
  /// fn(begin, end) over slices of [0, count), on the search threads when there is enough.
  void ForEachSlice(size_t count, const std::function<void(size_t, size_t)>& fn) {
    if (count < kMinRefsForHelpers || pool_ == nullptr) {
      if (count > 0) fn(0, count);
      return;
    }
    pool_->ParallelFor((count + kRefsPerTask - 1) / kRefsPerTask, [&](size_t task) {
      fn(task * kRefsPerTask, std::min(count, (task + 1) * kRefsPerTask));
    });
  }
  void RefineLevel2All(const std::vector<Ref>& refs) ABSL_SHARED_LOCKS_REQUIRED(index_.mutex()) {
    ForEachSlice(refs.size(), [&](size_t begin, size_t end) {
      index_.mutex().AssertReaderHeld();  // by the search's caller
      for (size_t i = begin; i < end; ++i) RefineLevel2(refs[i]);
    });
  }

  const EventIndex& index_;
  const IndexQuery& q_;
  const FullVectorReader& read_;
  SearchPool* pool_;
  const candidate_kernels::Kernels& kernels_ = candidate_kernels::Active();
  std::vector<Part>& parts_;
  uint32_t num_parts_;
  criteria::Combination combination_;
  std::optional<CodeQuery> text_, image_;
  criteria::Ranges ranges_;
  std::optional<Linear> proximity_linear_, relevance_linear_, recency_linear_;
  candidate_kernels::ScoreBoundTerms score_terms_;  ///< the Linears and weights, for kernels
  Interruption interruption_;
  std::atomic<uint64_t> level2_count_{0}, exact_count_{0};  ///< for SearchStats
};

void Search::Level1(Part& part, const EventIndex::Codes& codes,
                    const std::vector<uint32_t>& rows_of, const CodeQuery& query,
                    const CodeLayout& layout) {
  // Sized once, written by index: push_back's capacity check was a tenth of this function.
  if (part.rows.size() < part.n) {
    part.rows.resize(part.n);
    part.owners.resize(part.n);
    part.dots.resize(part.n);
  }
  uint32_t count = 0;
  for (uint32_t j = 0; j < part.n; ++j) {
    const uint32_t row = rows_of[part.slot[j]];
    part.rows[count] = row;
    part.owners[count] = j;
    count += row != EventIndex::kNoRow;
  }
  kernels::Int8DotBatch()(codes.codes.data(), layout.code_bytes(), part.rows.data(), count,
                          query.quantized.data(), layout.padded_dim, part.dots.data());
  kernels_.add_level1(query, codes.params.data(), part.rows.data(), part.dots.data(),
                      part.owners.data(), count, part.lo.data(), part.hi.data());
  // Only a query with both modalities takes means.
  if (text_ && image_) {
    for (uint32_t r = 0; r < count; ++r) ++part.shared[part.owners[r]];
  }
}

void Search::ScanChunk(size_t c) {
  const EventIndex::Chunk& chunk = index_.chunk(c);
  Part& part = parts_[c];
  part.Reset(chunk.size());
  const RetrievalParams& p = q_.params;
  const bool filtered = q_.filter.created.created_after || q_.filter.created.created_before ||
                        q_.filter.filter_places || q_.filter.filter_kinds || q_.filter.filter_names;
  for (uint32_t s = 0; s < chunk.size(); ++s) {
    if (!(chunk.flags[s] & EventIndex::kLive)) continue;
    if (filtered && !EventIndex::Matches(q_.filter, chunk, s)) continue;
    part.slot[part.n++] = s;
  }
  const uint32_t n = part.n;
  const uint32_t* slot = part.slot.data();

  if (combination_.proximity_used) {
    const candidate_kernels::LocationColumns columns{chunk.x.data(), chunk.y.data(), chunk.z.data(),
                                                     chunk.flags.data(), EventIndex::kHasLocation};
    part.proximity_range =
        kernels_.proximity(columns, slot, n, *q_.location, p.epsilon_m, part.proximity.data());
  }
  kernels_.recency(chunk.last_accessed_at.data(), slot, n, q_.time, p.recency_decay_per_hour,
                   part.recency_lo.data(), part.recency_hi.data());
  part.recency_lo_range = kernels_.extremes(part.recency_lo.data(), n);
  part.recency_hi_range = kernels_.extremes(part.recency_hi.data(), n);
  std::fill_n(part.refined.begin(), n, kLevel1);
  std::fill_n(part.lo.begin(), n, 0.0);
  std::fill_n(part.hi.begin(), n, 0.0);
  if (!combination_.relevance_used || n == 0) return;
  if (text_ && image_) std::fill_n(part.shared.begin(), n, 0);
  if (text_) Level1(part, chunk.text, chunk.text_row, *text_, index_.text_layout());
  if (image_) Level1(part, chunk.image, chunk.image_row, *image_, index_.image_layout());
  double* lo = part.lo.data();
  double* hi = part.hi.data();
  if (text_ && image_) {
    for (uint32_t j = 0; j < n; ++j) {
      // No modality in common: relevance is exactly 0. Two: the mean, as the reference takes it.
      if (part.shared[j] == 2) {
        lo[j] *= 0.5;
        hi[j] *= 0.5;
      }
    }
  }
  part.max_lo = kernels_.extremes(lo, n).max;
  part.min_hi = kernels_.extremes(hi, n).min;
}

void Search::RefineLevel2(Ref ref) {
  Part& part = parts_[ref.part];
  // Once exact, or once narrowed, there is nothing left to narrow.
  if (part.refined[ref.pos] != kLevel1) return;
  part.refined[ref.pos] = kLevel2;
  level2_count_.fetch_add(1, std::memory_order_relaxed);
  const std::optional<Bounds> level2 = Level2Relevance(
      index_, ref.part, part.slot[ref.pos], text_ ? &*text_ : nullptr, image_ ? &*image_ : nullptr);
  if (!level2) return;
  // Both brackets hold, so their intersection does.
  part.lo[ref.pos] = std::max(part.lo[ref.pos], level2->lo);
  part.hi[ref.pos] = std::min(part.hi[ref.pos], level2->hi);
}

absl::Status Search::RefineExact(const std::vector<Ref>& refs) {
  std::vector<Ref> pending;
  std::vector<VectorRequest> requests;
  for (Ref ref : refs) {
    if (parts_[ref.part].refined[ref.pos] == kExact) continue;
    const EventIndex::Chunk& chunk = index_.chunk(ref.part);
    const uint32_t s = parts_[ref.part].slot[ref.pos];
    const bool text = text_ && chunk.text_row[s] != EventIndex::kNoRow;
    const bool image = image_ && chunk.image_row[s] != EventIndex::kNoRow;
    if (!text && !image) {
      SetExact(ref, 0.0);  // no modality in common
      continue;
    }
    pending.push_back(ref);
    requests.push_back(VectorRequest{chunk.ids[s], text, image});
  }
  // Reading and the full cosines are the slow part: each slice reads its own batch.
  absl::Mutex failure_mu;
  absl::Status failure;
  ForEachSlice(pending.size(), [&](size_t begin, size_t end) {
    std::vector<FullVectors> vectors;
    if (absl::Status read = read_(std::span(requests).subspan(begin, end - begin), vectors);
        !read.ok()) {
      absl::MutexLock lock(&failure_mu);
      failure.Update(read);
      return;
    }
    for (size_t i = begin; i < end; ++i) {
      const FullVectors& v = vectors[i - begin];
      SetExact(pending[i],
               criteria::Relevance(q_.text_embedding, v.text, q_.image_embedding, v.image));
    }
  });
  return failure;
}

void Search::SetExact(Ref ref, double value) {
  Part& part = parts_[ref.part];
  part.refined[ref.pos] = kExact;
  part.lo[ref.pos] = part.hi[ref.pos] = value;
  exact_count_.fetch_add(1, std::memory_order_relaxed);
}

absl::Status Search::FindRelevanceExtremes() {
  // For each extreme: everything whose bracket reaches past the best bound so far may hold it;
  // narrow those with level 2, then compute those still reaching exactly.
  for (const bool want_max : {true, false}) {
    double bound = want_max ? -INFINITY : INFINITY;
    for (uint32_t pi = 0; pi < num_parts_; ++pi) {
      bound = want_max ? std::max(bound, parts_[pi].max_lo) : std::min(bound, parts_[pi].min_hi);
    }
    const std::vector<Ref> reach =
        want_max ? Select(&Part::hi, bound, /*at_least=*/true) : Select(&Part::lo, bound, false);
    RefineLevel2All(reach);
    for (Ref ref : reach) {
      const Part& part = parts_[ref.part];
      bound = want_max ? std::max(bound, part.lo[ref.pos]) : std::min(bound, part.hi[ref.pos]);
    }
    std::vector<Ref> still;
    for (Ref ref : reach) {
      const Part& part = parts_[ref.part];
      if (want_max ? part.hi[ref.pos] >= bound : part.lo[ref.pos] <= bound) still.push_back(ref);
    }
    RETURN_IF_ERROR(RefineExact(still));
    double extreme = want_max ? -INFINITY : INFINITY;
    for (Ref ref : still) {
      const double exact = ExactRelevance(ref);
      extreme = want_max ? std::max(extreme, exact) : std::min(extreme, exact);
    }
    (want_max ? ranges_.relevance.max : ranges_.relevance.min) = extreme;
  }
  return absl::OkStatus();
}

candidate_kernels::ScoreBoundTerms Search::ScoreTerms() const {
  const RetrievalParams& p = q_.params;
  const auto term = [](double weight, const std::optional<Linear>& linear) {
    candidate_kernels::ScoreBoundTerms::Term t;
    t.weight = weight;
    if (linear) {
      t.constant = linear->constant;
      t.offset = linear->offset;
      t.scale = linear->scale;
    }
    return t;
  };
  candidate_kernels::ScoreBoundTerms terms;
  terms.recency = term(p.recency_weight, recency_linear_);
  terms.proximity = term(p.proximity_weight, proximity_linear_);
  terms.relevance = term(p.relevance_weight, relevance_linear_);
  terms.proximity_used = combination_.proximity_used;
  terms.relevance_used = combination_.relevance_used;
  terms.weight_sum = combination_.weight_sum;
  terms.slack = kScoreSlack;
  return terms;
}

void Search::ScoreBoundsAll(Part& part) const {
  kernels_.score_bounds(score_terms_, part.recency_lo.data(), part.recency_hi.data(),
                        part.proximity.data(), part.lo.data(), part.hi.data(), part.n,
                        part.score_lo.data(), part.score_hi.data());
}

void Search::FindRecencyExtremes() {
  criteria::Extremes lo, hi;
  for (uint32_t pi = 0; pi < num_parts_; ++pi) {
    lo.Merge(parts_[pi].recency_lo_range);
    hi.Merge(parts_[pi].recency_hi_range);
  }
  // The maximum lies in [lo.max, hi.max]: when that is one value (exact brackets, or old events
  // all at exactly 0), it is the answer; otherwise it is among the brackets reaching lo.max.
  // Likewise the minimum in [lo.min, hi.min].
  const auto exact = [&](Ref ref) {
    index_.mutex().AssertReaderHeld();  // by the search's caller
    const Part& part = parts_[ref.part];
    return part.recency_lo[ref.pos] == part.recency_hi[ref.pos] ? part.recency_lo[ref.pos]
                                                                : ExactRecency(ref);
  };
  if (lo.max == hi.max) {
    ranges_.recency.max = lo.max;
  } else {
    for (const Ref ref : Select(&Part::recency_hi, lo.max, /*at_least=*/true)) {
      ranges_.recency.max = std::max(ranges_.recency.max, exact(ref));
    }
  }
  if (lo.min == hi.min) {
    ranges_.recency.min = hi.min;
  } else {
    for (const Ref ref : Select(&Part::recency_lo, hi.min, /*at_least=*/false)) {
      ranges_.recency.min = std::min(ranges_.recency.min, exact(ref));
    }
  }
}

void Search::ScoreBounds(Part& part, uint32_t j) const {
  kernels_.score_bounds(score_terms_, &part.recency_lo[j], &part.recency_hi[j], &part.proximity[j],
                        &part.lo[j], &part.hi[j], 1, &part.score_lo[j], &part.score_hi[j]);
}

absl::StatusOr<Ranking> Search::Run(SearchStats* stats) {
  index_.mutex().AssertReaderHeld();
  const RetrievalParams& p = q_.params;
  RETURN_IF_ERROR(combination_.Check());
  Ranking ranking;
  ranking.proximity_used = combination_.proximity_used;
  ranking.relevance_used = combination_.relevance_used;
  if (q_.filter.matches_nothing) return ranking;

  // Steps 1 and 2: one parallel pass over the chunks gives the candidates, their exact
  // proximity and recency, and level-1 relevance brackets. The thread's scratch may hold more
  // parts, left from a larger agent: only the first num_parts_ belong to this search.
  if (parts_.size() < num_parts_) parts_.resize(num_parts_);
  // The scan is the bulk of the work: a cancelled or late call stops between chunks.
  ParallelFor(num_parts_, [&](size_t c) {
    index_.mutex().AssertReaderHeld();  // by the search's caller
    if (!interruption_.Stop()) ScanChunk(c);
  });
  if (interruption_.Stop()) return interruption_.status();
  uint64_t candidates = 0;
  for (uint32_t i = 0; i < num_parts_; ++i) {
    candidates += parts_[i].n;
    ranges_.proximity.Merge(parts_[i].proximity_range);
  }
  if (stats) stats->candidates = candidates;
  if (candidates == 0) return ranking;

  // Step 3: the exact extremes of recency (from its brackets) and of relevance.
  FindRecencyExtremes();
  if (combination_.relevance_used) {
    RETURN_IF_ERROR(FindRelevanceExtremes());
  }
  if (combination_.proximity_used) proximity_linear_.emplace(ranges_.proximity);
  if (combination_.relevance_used) relevance_linear_.emplace(ranges_.relevance);
  recency_linear_.emplace(ranges_.recency);
  score_terms_ = ScoreTerms();

  // Steps 4 and 5: score brackets for everyone and each part's k-th best lower bound; the
  // largest of those is at most the overall k-th best, so everything whose upper bound falls
  // below it is out. Narrow the rest, take the k-th best lower bound again, and score what
  // still reaches it exactly.
  const size_t k = q_.top_k;
  std::vector<double> part_threshold(num_parts_);
  ForEachPart([&](Part& part, uint32_t pi) {
    ScoreBoundsAll(part);
    KthLargest kth(k);
    const double* score_lo = part.score_lo.data();
    // Most bounds lose to the k-th so far: skipped a vector at a time.
    for (uint32_t j = 0; (j = kernels_.find_above(score_lo, j, part.n, kth.Value())) < part.n;
         ++j) {
      kth.Push(score_lo[j]);
    }
    part_threshold[pi] = kth.Value();
  });
  const double threshold = *std::max_element(part_threshold.begin(), part_threshold.end());
  const std::vector<Ref> survivors = Select(&Part::score_hi, threshold, /*at_least=*/true);
  ForEachSlice(survivors.size(), [&](size_t begin, size_t end) {
    index_.mutex().AssertReaderHeld();  // by the search's caller
    for (size_t i = begin; i < end; ++i) {
      if (combination_.relevance_used) RefineLevel2(survivors[i]);
      ScoreBounds(parts_[survivors[i].part], survivors[i].pos);
    }
  });
  KthLargest narrowed(k);
  for (Ref ref : survivors) narrowed.Push(parts_[ref.part].score_lo[ref.pos]);
  const double threshold2 = std::max(threshold, narrowed.Value());
  struct Finalist {
    uint64_t id = 0;
    criteria::Raw raw;
    double score = 0.0;
  };
  std::vector<Ref> reaching;
  for (Ref ref : survivors) {
    if (parts_[ref.part].score_hi[ref.pos] >= threshold2) reaching.push_back(ref);
  }
  if (combination_.relevance_used) {
    RETURN_IF_ERROR(RefineExact(reaching));
  }
  std::vector<Finalist> finalists;
  for (Ref ref : reaching) {
    const Part& part = parts_[ref.part];
    Finalist f;
    f.id = index_.chunk(ref.part).ids[part.slot[ref.pos]];
    if (combination_.proximity_used) f.raw.proximity = part.proximity[ref.pos];
    f.raw.recency = ExactRecency(ref);
    if (combination_.relevance_used) f.raw.relevance = ExactRelevance(ref);
    f.score = criteria::ScoreOf(p, combination_, ranges_, f.raw);
    finalists.push_back(f);
  }
  const size_t top = std::min<size_t>(k, finalists.size());
  std::partial_sort(finalists.begin(), finalists.begin() + static_cast<ptrdiff_t>(top),
                    finalists.end(), [](const Finalist& a, const Finalist& b) {
                      return criteria::Better(a.score, a.id, b.score, b.id);
                    });
  for (size_t r = 0; r < top; ++r) {
    ranking.top.push_back(RankedCandidate{
        0, criteria::MakeScored(finalists[r].id, p, combination_, ranges_, finalists[r].raw)});
  }
  if (stats) {
    stats->level2 = level2_count_.load();
    stats->exact = exact_count_.load();
  }
  return ranking;
}

}  // namespace

absl::StatusOr<Ranking> SearchExact(const EventIndex& index, const IndexQuery& query,
                                    const FullVectorReader& read_vectors, SearchPool* pool,
                                    SearchStats* stats) ABSL_SHARED_LOCKS_REQUIRED(index.mutex()) {
  Search search(index, query, read_vectors, pool);
  return search.Run(stats);
}

}  // namespace ella::engine
