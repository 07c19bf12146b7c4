#include "episodic/approximate_search.h"

#include <algorithm>
#include <cmath>

#include "ella/base/status_macros.h"
#include "episodic/criteria.h"
#include "index/interruption.h"

namespace ella::engine {
namespace {

constexpr size_t kNearest = 4096;       ///< events gathered around the query location, at least
constexpr size_t kRecent = 4096;        ///< most recently created events
constexpr size_t kSample = 2048;        ///< even sample of the whole memory
constexpr size_t kNearClusters = 4096;  ///< members of the clusters most similar to the query
constexpr size_t kFarClusters = 2048;   ///< members of the least similar clusters
constexpr size_t kRescoreFactor = 4;

struct Scored {
  uint32_t global = 0;
  criteria::Raw raw;
  double score = 0.0;
  uint64_t id = 0;
};

/// The shortlist as one bit per global slot: adding is cheap and duplicates vanish, and the
/// scoring pass reads the chunks in order.
class Shortlist {
 public:
  explicit Shortlist(const EventIndex& index)
      : words_per_chunk_(EventIndex::kChunkEvents / 64),
        bits_(index.chunk_count() * words_per_chunk_, 0) {}

  void Add(uint32_t global) { bits_[global / 64] |= uint64_t{1} << (global % 64); }
  /// The chunk's words (kChunkEvents bits).
  const uint64_t* chunk_bits(size_t chunk) const { return &bits_[chunk * words_per_chunk_]; }
  size_t words_per_chunk() const { return words_per_chunk_; }

 private:
  size_t words_per_chunk_;
  std::vector<uint64_t> bits_;
};

/// What the scoring pass found in one chunk.
struct ChunkResult {
  std::vector<Scored> scored;
  criteria::Ranges ranges;
};

/// Scores the shortlisted, live, matching events of one chunk: exact proximity and recency,
/// and for relevance the middle of the level-1 bracket (within a few thousandths).
void ScoreChunk(const EventIndex& index, size_t c, const Shortlist& list, const IndexQuery& q,
                const criteria::Combination& combination, const CodeQuery* text,
                const CodeQuery* image, ChunkResult& out)
    ABSL_SHARED_LOCKS_REQUIRED(index.mutex()) {
  const EventIndex::Chunk& chunk = index.chunk(c);
  const uint64_t* bits = list.chunk_bits(c);
  std::vector<uint32_t> slots;
  for (size_t w = 0; w < list.words_per_chunk(); ++w) {
    for (uint64_t word = bits[w]; word != 0; word &= word - 1) {
      const uint32_t s = static_cast<uint32_t>(w * 64 + static_cast<size_t>(__builtin_ctzll(word)));
      if (s >= chunk.size() || !(chunk.flags[s] & EventIndex::kLive)) continue;
      if (EventIndex::Matches(q.filter, chunk, s)) slots.push_back(s);
    }
  }
  if (slots.empty()) return;
  std::vector<double> relevance_sum(slots.size(), 0.0);
  std::vector<uint8_t> shared(slots.size(), 0);
  std::vector<uint32_t> rows, owners;
  std::vector<int32_t> dots;
  const auto add_relevance = [&](const CodeQuery* query, const EventIndex::Codes& codes,
                                 const std::vector<uint32_t>& row_of, const CodeLayout& layout) {
    if (query == nullptr) return;
    rows.clear();
    owners.clear();
    for (size_t i = 0; i < slots.size(); ++i) {
      if (row_of[slots[i]] == EventIndex::kNoRow) continue;
      rows.push_back(row_of[slots[i]]);
      owners.push_back(static_cast<uint32_t>(i));
    }
    dots.resize(rows.size());
    kernels::Int8DotBatch()(codes.codes.data(), layout.code_bytes(), rows.data(), rows.size(),
                            query->quantized.data(), layout.padded_dim, dots.data());
    for (size_t i = 0; i < rows.size(); ++i) {
      const Bounds b = Level1Bounds(*query, codes.params[rows[i]], dots[i]);
      relevance_sum[owners[i]] += (b.lo + b.hi) / 2;
      ++shared[owners[i]];
    }
  };
  if (combination.relevance_used) {
    add_relevance(text, chunk.text, chunk.text_row, index.text_layout());
    add_relevance(image, chunk.image, chunk.image_row, index.image_layout());
  }
  const RetrievalParams& p = q.params;
  out.scored.resize(slots.size());
  for (size_t i = 0; i < slots.size(); ++i) {
    const uint32_t s = slots[i];
    Scored& e = out.scored[i];
    e.global = EventIndex::Global(c, s);
    e.id = chunk.ids[s];
    e.raw.proximity = (chunk.flags[s] & EventIndex::kHasLocation)
                          ? criteria::Proximity(
                                *q.location, Vec3{chunk.x[s], chunk.y[s], chunk.z[s]}, p.epsilon_m)
                          : 0.0;
    e.raw.recency = criteria::Recency(q.time, chunk.last_accessed_at[s], p.recency_decay_per_hour);
    out.ranges.proximity.Add(e.raw.proximity);
    out.ranges.recency.Add(e.raw.recency);
    if (combination.relevance_used) {
      e.raw.relevance = shared[i] == 0 ? 0.0 : relevance_sum[i] / shared[i];
      out.ranges.relevance.Add(e.raw.relevance);
    }
  }
}

/// Events in grid rings around the query until at least kNearest are found or the rings cover
/// every location.
void AddNearest(const EventIndex& index, const Vec3& at, Shortlist& list)
    ABSL_SHARED_LOCKS_REQUIRED(index.mutex()) {
  const int64_t cx = EventIndex::CellCoordinate(at.x), cy = EventIndex::CellCoordinate(at.y);
  const int64_t reach = std::max({std::abs(EventIndex::CellCoordinate(index.box_min().x) - cx),
                                  std::abs(EventIndex::CellCoordinate(index.box_max().x) - cx),
                                  std::abs(EventIndex::CellCoordinate(index.box_min().y) - cy),
                                  std::abs(EventIndex::CellCoordinate(index.box_max().y) - cy)});
  size_t added = 0;
  for (int64_t r = 0; r <= reach && added < kNearest; ++r) {
    for (int64_t dx = -r; dx <= r; ++dx) {
      for (int64_t dy = -r; dy <= r; ++dy) {
        if (std::max(std::abs(dx), std::abs(dy)) != r) continue;  // the ring only
        if (const EventIndex::GridCell* cell = index.Cell(cx + dx, cy + dy)) {
          for (uint32_t g : cell->slots) list.Add(g);
          added += cell->slots.size();
        }
      }
    }
  }
}

/// The smallest proximity of any live event: the farthest one's, found cell by cell in
/// decreasing order of the cells' farthest corners (0 when an event has no location).
double MinimumProximity(const EventIndex& index, const Vec3& at, double epsilon_m)
    ABSL_SHARED_LOCKS_REQUIRED(index.mutex()) {
  if (index.live_without_location() > 0) return 0.0;
  const auto farthest_corner = [&](const EventIndex::GridCell& cell) {
    const double dx = std::max(std::abs(cell.min.x - at.x), std::abs(cell.max.x - at.x));
    const double dy = std::max(std::abs(cell.min.y - at.y), std::abs(cell.max.y - at.y));
    const double dz = std::max(std::abs(cell.min.z - at.z), std::abs(cell.max.z - at.z));
    return dx * dx + dy * dy + dz * dz;
  };
  std::vector<std::pair<double, const EventIndex::GridCell*>> cells;
  cells.reserve(index.cells().size());
  for (const auto& [key, cell] : index.cells()) cells.emplace_back(farthest_corner(cell), &cell);
  std::sort(cells.begin(), cells.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  double farthest = -1.0;
  std::optional<Vec3> where;
  for (const auto& [bound, cell] : cells) {
    if (bound <= farthest) break;
    for (uint32_t g : cell->slots) {
      const EventIndex::Chunk& chunk = index.chunk(g / EventIndex::kChunkEvents);
      const uint32_t s = g % EventIndex::kChunkEvents;
      if (!(chunk.flags[s] & EventIndex::kLive)) continue;
      const Vec3 p{chunk.x[s], chunk.y[s], chunk.z[s]};
      const double d =
          (p.x - at.x) * (p.x - at.x) + (p.y - at.y) * (p.y - at.y) + (p.z - at.z) * (p.z - at.z);
      if (d > farthest) {
        farthest = d;
        where = p;
      }
    }
  }
  return where ? criteria::Proximity(at, *where, epsilon_m) : 0.0;
}

/// The members of the clusters the query probes in one modality.
void AddClusters(const RelevanceClusters& clusters, const CodeQuery& query, Shortlist& list) {
  for (uint32_t c : clusters.Probe(query, kNearClusters, kFarClusters)) {
    for (uint32_t g : clusters.members(c)) list.Add(g);
  }
}

/// The modalities' code queries: empty for a modality the query lacks.
struct CodeQueries {
  std::optional<CodeQuery> text, image;
};

/// The shortlist: events around the query location, the most recent ones, those retrievals
/// touched lately, members of the relevance clusters nearest and farthest from each modality's
/// query, and an even sample of the whole memory.
Shortlist BuildShortlist(const EventIndex& index, const IndexQuery& q, const CodeQueries& codes)
    ABSL_SHARED_LOCKS_REQUIRED(index.mutex()) {
  Shortlist list(index);
  AddNearest(index, *q.location, list);
  size_t recent = 0;
  for (size_t c = index.chunk_count(); c-- > 0 && recent < kRecent;) {
    const EventIndex::Chunk& chunk = index.chunk(c);
    for (uint32_t s = chunk.size(); s-- > 0 && recent < kRecent;) {
      list.Add(EventIndex::Global(c, s));
      recent += (chunk.flags[s] & EventIndex::kLive) && EventIndex::Matches(q.filter, chunk, s);
    }
  }
  for (uint32_t g : index.recently_touched()) list.Add(g);
  if (codes.text) AddClusters(index.text_clusters(), *codes.text, list);
  if (codes.image) AddClusters(index.image_clusters(), *codes.image, list);
  const uint64_t stride = std::max<uint64_t>(1, index.slots() / kSample);
  for (size_t c = 0; c < index.chunk_count(); ++c) {
    for (uint32_t s = static_cast<uint32_t>((c * EventIndex::kChunkEvents) % stride);
         s < index.chunk(c).size(); s += static_cast<uint32_t>(stride)) {
      list.Add(EventIndex::Global(c, s));
    }
  }
  return list;
}

/// Exact proximity and recency, relevance estimates, and the extremes they show, for every
/// shortlisted event: chunk by chunk, on every core when the memory is large.
absl::Status ScoreShortlist(const EventIndex& index, const Shortlist& list, const IndexQuery& q,
                            const criteria::Combination& combination, const CodeQueries& codes,
                            SearchPool* pool, criteria::Ranges& ranges, std::vector<Scored>& scored)
    ABSL_SHARED_LOCKS_REQUIRED(index.mutex()) {
  std::vector<ChunkResult> parts(index.chunk_count());
  Interruption interruption(q.interrupted);
  const auto score_chunk = [&](size_t c) {
    index.mutex().AssertReaderHeld();  // by the search's caller
    if (interruption.Stop()) return;
    ScoreChunk(index, c, list, q, combination, codes.text ? &*codes.text : nullptr,
               codes.image ? &*codes.image : nullptr, parts[c]);
  };
  if (pool != nullptr && parts.size() >= kMinChunksForHelpers) {
    pool->ParallelFor(parts.size(), score_chunk);
  } else {
    for (size_t c = 0; c < parts.size(); ++c) score_chunk(c);
  }
  if (interruption.Stop()) return interruption.status();
  for (ChunkResult& part : parts) {
    ranges.proximity.Merge(part.ranges.proximity);
    ranges.recency.Merge(part.ranges.recency);
    ranges.relevance.Merge(part.ranges.relevance);
    scored.insert(scored.end(), part.scored.begin(), part.scored.end());
  }
  return absl::OkStatus();
}

/// Scores every event against the ranges and keeps the best `keep`, best first.
void KeepBest(const RetrievalParams& p, const criteria::Combination& combination,
              const criteria::Ranges& ranges, size_t keep, std::vector<Scored>& scored) {
  for (Scored& e : scored) e.score = criteria::ScoreOf(p, combination, ranges, e.raw);
  keep = std::min(keep, scored.size());
  std::partial_sort(scored.begin(), scored.begin() + static_cast<ptrdiff_t>(keep), scored.end(),
                    [](const Scored& a, const Scored& b) {
                      return criteria::Better(a.score, a.id, b.score, b.id);
                    });
  scored.resize(keep);
}

/// Replaces the estimated relevance of the events with their exact one from the full vectors
/// (one batch read) and widens the relevance range with it; returns how many were re-scored.
absl::StatusOr<uint64_t> RescoreRelevance(const EventIndex& index, const IndexQuery& q,
                                          const CodeQueries& codes,
                                          const FullVectorReader& read_vectors,
                                          criteria::Ranges& ranges, std::vector<Scored>& scored)
    ABSL_SHARED_LOCKS_REQUIRED(index.mutex()) {
  std::vector<Scored*> pending;
  std::vector<VectorRequest> requests;
  for (Scored& e : scored) {
    const EventIndex::Chunk& chunk = index.chunk(e.global / EventIndex::kChunkEvents);
    const uint32_t s = e.global % EventIndex::kChunkEvents;
    const bool t = codes.text && chunk.text_row[s] != EventIndex::kNoRow;
    const bool i = codes.image && chunk.image_row[s] != EventIndex::kNoRow;
    if (!t && !i) continue;
    pending.push_back(&e);
    requests.push_back(VectorRequest{e.id, t, i});
  }
  std::vector<FullVectors> vectors;
  RETURN_IF_ERROR(read_vectors(requests, vectors));
  for (size_t i = 0; i < pending.size(); ++i) {
    pending[i]->raw.relevance =
        criteria::Relevance(q.text_embedding, vectors[i].text, q.image_embedding, vectors[i].image);
    ranges.relevance.Add(pending[i]->raw.relevance);
  }
  return pending.size();
}

}  // namespace

absl::StatusOr<Ranking> SearchApproximate(const EventIndex& index, const IndexQuery& q,
                                          const FullVectorReader& read_vectors, SearchPool* pool,
                                          SearchStats* stats)
    ABSL_SHARED_LOCKS_REQUIRED(index.mutex()) {
  if (!q.location || !index.has_locations() || q.filter.matches_nothing) {
    return SearchExact(index, q, read_vectors, pool, stats);
  }
  const RetrievalParams& p = q.params;
  const criteria::Combination combination =
      criteria::Combination::Of(p, true, !q.text_embedding.empty() || !q.image_embedding.empty());
  RETURN_IF_ERROR(combination.Check());
  CodeQueries codes;
  if (!q.text_embedding.empty()) codes.text.emplace(index.text_layout(), q.text_embedding);
  if (!q.image_embedding.empty()) codes.image.emplace(index.image_layout(), q.image_embedding);

  const Shortlist list = BuildShortlist(index, q, codes);
  criteria::Ranges ranges;
  std::vector<Scored> scored;
  RETURN_IF_ERROR(ScoreShortlist(index, list, q, combination, codes, pool, ranges, scored));
  const size_t candidates = scored.size();
  if (candidates < q.top_k) return SearchExact(index, q, read_vectors, pool, stats);
  // The nearest events are in the shortlist; the farthest one is found from the grid.
  ranges.proximity.Add(MinimumProximity(index, *q.location, p.epsilon_m));

  KeepBest(p, combination, ranges, kRescoreFactor * q.top_k, scored);
  uint64_t rescored = 0;
  if (combination.relevance_used) {
    ASSIGN_OR_RETURN(rescored, RescoreRelevance(index, q, codes, read_vectors, ranges, scored));
  }
  KeepBest(p, combination, ranges, q.top_k, scored);

  Ranking ranking;
  ranking.proximity_used = true;
  ranking.relevance_used = combination.relevance_used;
  for (const Scored& e : scored) {
    ranking.top.push_back(
        RankedCandidate{0, criteria::MakeScored(e.id, p, combination, ranges, e.raw)});
  }
  if (stats) {
    stats->candidates = candidates;
    stats->exact = rescored;
  }
  return ranking;
}

}  // namespace ella::engine
