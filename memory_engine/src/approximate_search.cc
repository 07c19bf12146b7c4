#include "approximate_search.h"

#include <algorithm>
#include <cmath>

#include "criteria.h"

namespace ella::engine {
namespace {

constexpr size_t kNearest = 4096;  ///< events gathered around the query location, at least
constexpr size_t kRecent = 4096;   ///< most recently created events
constexpr size_t kSample = 4096;   ///< even sample of the whole memory
constexpr size_t kRescoreFactor = 4;

struct Scored {
  uint32_t global = 0;
  criteria::Raw raw;
  double score = 0.0;
  uint64_t id = 0;
};

class Shortlist {
 public:
  Shortlist(const EventIndex& index, const EventIndex::CompiledFilter& filter)
      : index_(index), filter_(filter) {}

  bool Add(uint32_t global) {
    const EventIndex::Chunk& chunk = index_.chunk(global / EventIndex::kChunkEvents);
    const uint32_t slot = global % EventIndex::kChunkEvents;
    if (!(chunk.flags[slot] & EventIndex::kLive)) return false;
    if (!EventIndex::Matches(filter_, chunk, slot)) return false;
    slots_.push_back(global);
    return true;
  }
  std::vector<uint32_t> Take() {
    std::sort(slots_.begin(), slots_.end());
    slots_.erase(std::unique(slots_.begin(), slots_.end()), slots_.end());
    return std::move(slots_);
  }
  size_t size() const { return slots_.size(); }

 private:
  const EventIndex& index_;
  const EventIndex::CompiledFilter& filter_;
  std::vector<uint32_t> slots_;
};

/// Events in grid rings around the query until at least kNearest are found or the rings cover
/// every location.
void AddNearest(const EventIndex& index, const Vec3& at, Shortlist& list) {
  const int64_t cx = EventIndex::CellCoordinate(at.x), cy = EventIndex::CellCoordinate(at.y);
  const int64_t reach = std::max({std::abs(EventIndex::CellCoordinate(index.box_min().x) - cx),
                                  std::abs(EventIndex::CellCoordinate(index.box_max().x) - cx),
                                  std::abs(EventIndex::CellCoordinate(index.box_min().y) - cy),
                                  std::abs(EventIndex::CellCoordinate(index.box_max().y) - cy)});
  const size_t before = list.size();
  for (int64_t r = 0; r <= reach && list.size() - before < kNearest; ++r) {
    for (int64_t dx = -r; dx <= r; ++dx) {
      for (int64_t dy = -r; dy <= r; ++dy) {
        if (std::max(std::abs(dx), std::abs(dy)) != r) continue;  // the ring only
        if (const EventIndex::GridCell* cell = index.Cell(cx + dx, cy + dy)) {
          for (uint32_t g : cell->slots) list.Add(g);
        }
      }
    }
  }
}

/// The smallest proximity of any live event: the farthest one's, found cell by cell in
/// decreasing order of the cells' farthest corners (0 when an event has no location).
double MinimumProximity(const EventIndex& index, const Vec3& at, double epsilon_m) {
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

}  // namespace

absl::StatusOr<Ranking> SearchApproximate(const EventIndex& index, const IndexQuery& q,
                                          const FullVectorReader& read_vectors, SearchPool* pool,
                                          SearchStats* stats) {
  if (!q.location || !index.has_locations() || q.filter.matches_nothing) {
    return SearchExact(index, q, read_vectors, pool, stats);
  }
  const RetrievalParams& p = q.params;
  const criteria::Combination combination =
      criteria::Combination::Of(p, true, !q.text_embedding.empty() || !q.image_embedding.empty());
  if (absl::Status s = combination.Check(); !s.ok()) return s;

  // The shortlist.
  Shortlist list(index, q.filter);
  AddNearest(index, *q.location, list);
  size_t recent = 0;
  for (size_t c = index.chunk_count(); c-- > 0 && recent < kRecent;) {
    for (uint32_t s = index.chunk(c).size(); s-- > 0 && recent < kRecent;) {
      recent += list.Add(EventIndex::Global(c, s));
    }
  }
  for (uint32_t g : index.recently_touched()) list.Add(g);
  const uint64_t stride = std::max<uint64_t>(1, index.slots() / kSample);
  for (size_t c = 0; c < index.chunk_count(); ++c) {
    for (uint32_t s = static_cast<uint32_t>((c * EventIndex::kChunkEvents) % stride);
         s < index.chunk(c).size(); s += static_cast<uint32_t>(stride)) {
      list.Add(EventIndex::Global(c, s));
    }
  }
  const std::vector<uint32_t> slots = list.Take();
  if (slots.size() < q.top_k) return SearchExact(index, q, read_vectors, pool, stats);

  // Exact proximity and recency, level-2 relevance estimates, and the extremes they show.
  std::optional<CodeQuery> text, image;
  if (!q.text_embedding.empty()) text.emplace(index.text_layout(), q.text_embedding);
  if (!q.image_embedding.empty()) image.emplace(index.image_layout(), q.image_embedding);
  criteria::Ranges ranges;
  std::vector<Scored> scored(slots.size());
  for (size_t i = 0; i < slots.size(); ++i) {
    const EventIndex::Chunk& chunk = index.chunk(slots[i] / EventIndex::kChunkEvents);
    const uint32_t s = slots[i] % EventIndex::kChunkEvents;
    Scored& e = scored[i];
    e.global = slots[i];
    e.id = chunk.ids[s];
    e.raw.proximity = (chunk.flags[s] & EventIndex::kHasLocation)
                          ? criteria::Proximity(
                                *q.location, Vec3{chunk.x[s], chunk.y[s], chunk.z[s]}, p.epsilon_m)
                          : 0.0;
    e.raw.recency = criteria::Recency(q.time, chunk.last_accessed_at[s], p.recency_decay_per_hour);
    if (combination.relevance_used) {
      // The bracket's middle: within a few thousandths of the cosine.
      const std::optional<Bounds> level2 =
          Level2Relevance(index, slots[i] / EventIndex::kChunkEvents, s, text ? &*text : nullptr,
                          image ? &*image : nullptr);
      e.raw.relevance = level2 ? (level2->lo + level2->hi) / 2 : 0.0;
      ranges.relevance.Add(e.raw.relevance);
    }
    ranges.proximity.Add(e.raw.proximity);
    ranges.recency.Add(e.raw.recency);
  }
  // The nearest events are in the shortlist; the farthest one is found from the grid.
  ranges.proximity.Add(MinimumProximity(index, *q.location, p.epsilon_m));

  const auto rank = [&](size_t keep) {
    for (Scored& e : scored) e.score = criteria::ScoreOf(p, combination, ranges, e.raw);
    keep = std::min(keep, scored.size());
    std::partial_sort(scored.begin(), scored.begin() + static_cast<ptrdiff_t>(keep), scored.end(),
                      [](const Scored& a, const Scored& b) {
                        return criteria::Better(a.score, a.id, b.score, b.id);
                      });
    scored.resize(keep);
  };
  rank(kRescoreFactor * q.top_k);
  uint64_t rescored = 0;
  if (combination.relevance_used) {
    std::vector<Scored*> pending;
    std::vector<VectorRequest> requests;
    for (Scored& e : scored) {
      const EventIndex::Chunk& chunk = index.chunk(e.global / EventIndex::kChunkEvents);
      const uint32_t s = e.global % EventIndex::kChunkEvents;
      const bool t = text && chunk.text_row[s] != EventIndex::kNoRow;
      const bool i = image && chunk.image_row[s] != EventIndex::kNoRow;
      if (!t && !i) continue;
      pending.push_back(&e);
      requests.push_back(VectorRequest{e.id, t, i});
    }
    std::vector<FullVectors> vectors;
    if (absl::Status st = read_vectors(requests, vectors); !st.ok()) return st;
    for (size_t i = 0; i < pending.size(); ++i) {
      pending[i]->raw.relevance = criteria::Relevance(q.text_embedding, vectors[i].text,
                                                      q.image_embedding, vectors[i].image);
      ranges.relevance.Add(pending[i]->raw.relevance);
    }
    rescored = pending.size();
  }
  rank(q.top_k);

  Ranking ranking;
  ranking.proximity_used = true;
  ranking.relevance_used = combination.relevance_used;
  for (const Scored& e : scored) {
    ranking.top.push_back(
        RankedCandidate{0, criteria::MakeScored(e.id, p, combination, ranges, e.raw)});
  }
  if (stats) {
    stats->candidates = slots.size();
    stats->exact = rescored;
  }
  return ranking;
}

}  // namespace ella::engine
