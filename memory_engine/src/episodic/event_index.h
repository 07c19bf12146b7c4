#pragma once

#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "core/agent_state.h"
#include "ella/engine/core/types.h"
#include "ella/engine/episodic/retrieval.h"
#include "episodic/relevance_clusters.h"
#include "index/vector_code.h"

namespace ella::engine {

/// One agent's events as the fast search reads them, all in RAM: filter fields, last access,
/// location and the compact codes of both embeddings (vector_code.h). The full vectors stay in
/// RocksDB, the source of truth, from which the index is rebuilt at start-up.
///
/// Events live in chunks of kChunkEvents slots in event id order. Appends go to the last chunk,
/// deletes leave tombstones, and Compact() drops them once they are a quarter of the slots.
///
/// Locking (FamilyState): readers hold mutex() shared for a whole search (and take their RocksDB
/// snapshot under it); writers hold it exclusively while they write RocksDB and update the index,
/// so a search always sees the index and its snapshot in the same state.
class EventIndex : public FamilyState {
 public:
  static constexpr uint32_t kChunkEvents = 4096;
  static constexpr uint32_t kNoRow = UINT32_MAX;

  enum Flag : uint8_t { kLive = 1, kHasLocation = 2 };

  /// One modality's codes within a chunk: rows appended as events with that modality arrive.
  struct Codes {
    std::vector<int8_t> codes;       ///< rows x layout.code_bytes()
    std::vector<CodeParams> params;  ///< one per row
  };

  struct Chunk {
    std::vector<uint64_t> ids;  ///< increasing
    std::vector<TimeMicros> created_at;
    std::vector<TimeMicros> last_accessed_at;
    std::vector<double> x, y, z;
    std::vector<uint8_t> flags;
    std::vector<uint32_t> place, kind;  ///< interned strings
    std::vector<uint32_t> names_begin;  ///< names of slot i: names[names_begin[i], [i + 1])
    std::vector<uint32_t> names;
    std::vector<uint32_t> text_row, image_row;  ///< kNoRow when the event lacks the modality
    std::vector<uint32_t> text_cluster, image_cluster;  ///< RelevanceClusters::kNone: none yet
    Codes text, image;
    uint32_t live = 0;

    uint32_t size() const { return static_cast<uint32_t>(ids.size()); }
  };

  /// An event ready to append: built outside any lock, because encoding takes time.
  struct Entry {
    uint64_t event_id = 0;
    TimeMicros created_at = 0;
    TimeMicros last_accessed_at = 0;
    std::optional<Vec3> location;
    std::string place, kind;
    std::vector<std::string> names;
    std::optional<CodeParams> text_params, image_params;
    std::vector<int8_t> text_codes, image_codes;
    /// Relevance clusters chosen ahead of Append (AssignClusters); kNone: Append chooses.
    uint32_t text_cluster = RelevanceClusters::kNone, image_cluster = RelevanceClusters::kNone;
  };

  /// A filter translated to interned ids; matches_nothing when a list names only unknown values.
  struct CompiledFilter {
    TimeRange created;
    std::vector<uint32_t> places, kinds, names;
    bool filter_places = false, filter_kinds = false, filter_names = false;
    bool matches_nothing = false;
  };

  EventIndex(uint32_t text_dim, uint32_t image_dim);

  /// Encodes an event's embeddings (empty spans: the event lacks that modality).
  Entry MakeEntry(uint64_t event_id, TimeMicros created_at, TimeMicros last_accessed_at,
                  const std::optional<Vec3>& location, std::string place, std::string kind,
                  std::vector<std::string> names, std::span<const float> text,
                  std::span<const float> image) const;

  /// Chooses the entry's relevance clusters, so that Append need not: for a caller that holds
  /// mutex() exclusively and runs this on several threads before appending (start-up).
  void AssignClusters(Entry& entry) const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  // ---- Writers: hold mutex() exclusively.
  /// Ids must be larger than every id appended before.
  void Append(Entry entry) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  /// false when the id is absent or already removed.
  bool Remove(uint64_t event_id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  /// Sets the last access time; false when the id is absent.
  bool Touch(uint64_t event_id, TimeMicros time) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  /// Rewrites the chunks without tombstones once they are a quarter of all slots.
  void MaybeCompact() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  // ---- Readers: hold mutex() shared.
  const CodeLayout& text_layout() const { return text_layout_; }
  const CodeLayout& image_layout() const { return image_layout_; }
  size_t chunk_count() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return chunks_.size(); }
  const Chunk& chunk(size_t i) const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return *chunks_[i]; }
  uint64_t slots() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return slots_; }
  CompiledFilter Compile(const EventFilter& filter) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  static bool Matches(const CompiledFilter& filter, const Chunk& chunk, uint32_t slot);
  /// Ids of live events with a name that `matches` accepts, newest first, at most max_events:
  /// the link from a semantic node to what the agent experienced with it.
  std::vector<uint64_t> EventsNaming(const std::function<bool(const std::string&)>& matches,
                                     size_t max_events) const ABSL_SHARED_LOCKS_REQUIRED(mu_);

  // ---- What approximate mode reads (also under the shared lock).
  /// Grid cell edge for the spatial lookup, in metres.
  static constexpr double kCellMetres = 8.0;
  /// Slots are numbered chunk * kChunkEvents + slot.
  static uint32_t Global(size_t chunk, uint32_t slot) {
    return static_cast<uint32_t>(chunk) * kChunkEvents + slot;
  }
  static int64_t CellCoordinate(double metres) {
    return static_cast<int64_t>(std::floor(metres / kCellMetres));
  }
  /// A grid cell: its slots with a location (tombstones included) and their bounding box.
  struct GridCell {
    std::vector<uint32_t> slots;
    Vec3 min, max;
  };
  /// Grid cell (cx, cy); null if no event was ever located there.
  const GridCell* Cell(int64_t cx, int64_t cy) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  const std::unordered_map<uint64_t, GridCell>& cells() const ABSL_SHARED_LOCKS_REQUIRED(mu_) {
    return grid_;
  }
  /// Live events without a location (their proximity is 0).
  uint64_t live_without_location() const ABSL_SHARED_LOCKS_REQUIRED(mu_) {
    return live_without_location_;
  }
  /// The bounding box of every location appended (deletes do not shrink it).
  bool has_locations() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return has_box_; }
  const Vec3& box_min() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return box_min_; }
  const Vec3& box_max() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return box_max_; }
  /// The slots most recently touched by retrievals, newest last.
  const std::deque<uint32_t>& recently_touched() const ABSL_SHARED_LOCKS_REQUIRED(mu_) {
    return touched_;
  }
  /// The inverted files over each modality's codes.
  const RelevanceClusters& text_clusters() const ABSL_SHARED_LOCKS_REQUIRED(mu_) {
    return text_clusters_;
  }
  const RelevanceClusters& image_clusters() const ABSL_SHARED_LOCKS_REQUIRED(mu_) {
    return image_clusters_;
  }

 private:
  static constexpr uint32_t kNoString = UINT32_MAX;

  uint32_t Intern(const std::string& s) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  uint32_t Lookup(const std::string& s) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  /// The chunk and slot holding the id, if any (tombstones included).
  std::optional<std::pair<size_t, uint32_t>> Find(uint64_t event_id) const
      ABSL_SHARED_LOCKS_REQUIRED(mu_);

  CodeLayout text_layout_, image_layout_;
  std::vector<std::unique_ptr<Chunk>> chunks_ ABSL_GUARDED_BY(mu_);
  std::unordered_map<std::string, uint32_t> strings_ ABSL_GUARDED_BY(mu_);
  void IndexLocation(size_t chunk, uint32_t slot) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  static uint64_t CellKey(int64_t cx, int64_t cy) {
    return (static_cast<uint64_t>(cx) << 32) ^ static_cast<uint32_t>(cy);
  }

  /// One modality's codes and clusters, as the clustering code reads them.
  struct Modality {
    Codes Chunk::*codes;
    std::vector<uint32_t> Chunk::*row;
    std::vector<uint32_t> Chunk::*cluster;
    const CodeLayout* layout;
    RelevanceClusters* clusters;
    uint64_t* rows;
  };
  Modality text_modality() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return {&Chunk::text,  &Chunk::text_row, &Chunk::text_cluster,
            &text_layout_, &text_clusters_,  &text_rows_};
  }
  Modality image_modality() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return {&Chunk::image,  &Chunk::image_row, &Chunk::image_cluster,
            &image_layout_, &image_clusters_,  &image_rows_};
  }
  /// Trains a new generation of the modality's clusters when its rows have grown enough, and
  /// gives rows that have no cluster yet (those before the first training) one.
  void MaybeTrain(const Modality& m) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  uint64_t live_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t slots_ ABSL_GUARDED_BY(mu_) = 0;
  RelevanceClusters text_clusters_ ABSL_GUARDED_BY(mu_), image_clusters_ ABSL_GUARDED_BY(mu_);
  /// Rows ever appended, per modality.
  uint64_t text_rows_ ABSL_GUARDED_BY(mu_) = 0, image_rows_ ABSL_GUARDED_BY(mu_) = 0;
  std::unordered_map<uint64_t, GridCell> grid_ ABSL_GUARDED_BY(mu_);
  uint64_t live_without_location_ ABSL_GUARDED_BY(mu_) = 0;
  bool has_box_ ABSL_GUARDED_BY(mu_) = false;
  Vec3 box_min_ ABSL_GUARDED_BY(mu_), box_max_ ABSL_GUARDED_BY(mu_);
  std::deque<uint32_t> touched_ ABSL_GUARDED_BY(mu_);  ///< at most kTouchedKept
  static constexpr size_t kTouchedKept = 1024;
};

/// The agent's event index.
inline EventIndex& IndexOf(const AgentState& agent) {
  return static_cast<EventIndex&>(*agent.episodic);
}

/// The mean of the level-2 cosine brackets over the modalities an event shares with the query
/// (a null query: the query lacks that modality); nullopt when it shares none.
std::optional<Bounds> Level2Relevance(const EventIndex& index, size_t chunk, uint32_t slot,
                                      const CodeQuery* text, const CodeQuery* image)
    ABSL_SHARED_LOCKS_REQUIRED(index.mutex());

}  // namespace ella::engine
