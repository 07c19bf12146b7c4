#include "episodic/event_index.h"

#include <algorithm>

namespace ella::engine {
namespace {

bool InCreatedRange(TimeMicros t, const TimeRange& range) {
  return (!range.created_after || t >= *range.created_after) &&
         (!range.created_before || t < *range.created_before);
}

bool Contains(const std::vector<uint32_t>& set, uint32_t v) {
  return std::find(set.begin(), set.end(), v) != set.end();
}

/// One modality of a slot being appended: pointers into an Entry or into another chunk.
struct CodeSource {
  const CodeParams* params = nullptr;  ///< null: the event lacks the modality
  const int8_t* codes = nullptr;
  uint32_t cluster = RelevanceClusters::kNone;
};

CodeSource SourceOf(const EventIndex::Codes& codes, const CodeLayout& layout, uint32_t row,
                    uint32_t cluster) {
  if (row == EventIndex::kNoRow) return {};
  return CodeSource{&codes.params[row], codes.codes.data() + row * layout.code_bytes(), cluster};
}

}  // namespace

EventIndex::EventIndex(uint32_t text_dim, uint32_t image_dim)
    : text_layout_(text_dim),
      image_layout_(image_dim),
      text_clusters_(text_layout_),
      image_clusters_(image_layout_) {}

EventIndex::Entry EventIndex::MakeEntry(uint64_t event_id, TimeMicros created_at,
                                        TimeMicros last_accessed_at,
                                        const std::optional<Vec3>& location, std::string place,
                                        std::string kind, std::vector<std::string> names,
                                        std::span<const float> text,
                                        std::span<const float> image) const {
  Entry e;
  e.event_id = event_id;
  e.created_at = created_at;
  e.last_accessed_at = last_accessed_at;
  e.location = location;
  e.place = std::move(place);
  e.kind = std::move(kind);
  e.names = std::move(names);
  if (!text.empty()) {
    e.text_codes.resize(text_layout_.code_bytes());
    e.text_params = EncodeVector(text_layout_, text, e.text_codes.data());
  }
  if (!image.empty()) {
    e.image_codes.resize(image_layout_.code_bytes());
    e.image_params = EncodeVector(image_layout_, image, e.image_codes.data());
  }
  return e;
}

void EventIndex::AssignClusters(Entry& entry) const {
  if (entry.text_params) entry.text_cluster = text_clusters_.Nearest(entry.text_codes.data());
  if (entry.image_params) entry.image_cluster = image_clusters_.Nearest(entry.image_codes.data());
}

uint32_t EventIndex::Intern(const std::string& s) {
  const auto [it, inserted] = strings_.try_emplace(s, static_cast<uint32_t>(strings_.size()));
  return it->second;
}

uint32_t EventIndex::Lookup(const std::string& s) const {
  const auto it = strings_.find(s);
  return it == strings_.end() ? kNoString : it->second;
}

std::vector<uint64_t> EventIndex::EventsNaming(
    const std::function<bool(const std::string&)>& matches, size_t max_events) const {
  std::vector<uint32_t> wanted;
  for (const auto& [name, id] : strings_) {
    if (matches(name)) wanted.push_back(id);
  }
  std::vector<uint64_t> ids;
  if (wanted.empty()) return ids;
  for (size_t c = chunks_.size(); c-- > 0 && ids.size() < max_events;) {
    const Chunk& chunk = *chunks_[c];
    for (uint32_t slot = chunk.size(); slot-- > 0 && ids.size() < max_events;) {
      if ((chunk.flags[slot] & kLive) == 0) continue;
      for (uint32_t n = chunk.names_begin[slot]; n < chunk.names_begin[slot + 1]; ++n) {
        if (std::find(wanted.begin(), wanted.end(), chunk.names[n]) != wanted.end()) {
          ids.push_back(chunk.ids[slot]);
          break;
        }
      }
    }
  }
  return ids;
}

namespace {

/// Appends one slot to `chunk`; shared by Append and compaction.
void AppendSlot(EventIndex::Chunk& chunk, const CodeLayout& text_layout,
                const CodeLayout& image_layout, uint64_t id, TimeMicros created,
                TimeMicros last_access, uint8_t flags, double x, double y, double z, uint32_t place,
                uint32_t kind, std::span<const uint32_t> names, const CodeSource& text,
                const CodeSource& image) {
  if (chunk.names_begin.empty()) chunk.names_begin.push_back(0);
  chunk.ids.push_back(id);
  chunk.created_at.push_back(created);
  chunk.last_accessed_at.push_back(last_access);
  chunk.x.push_back(x);
  chunk.y.push_back(y);
  chunk.z.push_back(z);
  chunk.flags.push_back(flags);
  chunk.place.push_back(place);
  chunk.kind.push_back(kind);
  chunk.names.insert(chunk.names.end(), names.begin(), names.end());
  chunk.names_begin.push_back(static_cast<uint32_t>(chunk.names.size()));
  const auto add = [&](EventIndex::Codes& codes, const CodeLayout& layout, const CodeSource& source,
                       std::vector<uint32_t>& rows, std::vector<uint32_t>& clusters) {
    clusters.push_back(source.cluster);
    if (source.params == nullptr) {
      rows.push_back(EventIndex::kNoRow);
      return;
    }
    rows.push_back(static_cast<uint32_t>(codes.params.size()));
    codes.params.push_back(*source.params);
    codes.codes.insert(codes.codes.end(), source.codes, source.codes + layout.code_bytes());
  };
  add(chunk.text, text_layout, text, chunk.text_row, chunk.text_cluster);
  add(chunk.image, image_layout, image, chunk.image_row, chunk.image_cluster);
  if (flags & EventIndex::kLive) ++chunk.live;
}

}  // namespace

void EventIndex::Append(Entry entry) {
  if (chunks_.empty() || chunks_.back()->size() == kChunkEvents) {
    chunks_.push_back(std::make_unique<Chunk>());
  }
  std::vector<uint32_t> names;
  names.reserve(entry.names.size());
  for (const std::string& name : entry.names) {
    const uint32_t id = Intern(name);
    if (!Contains(names, id)) names.push_back(id);
  }
  const Vec3 at = entry.location.value_or(Vec3{});
  const uint8_t flags = kLive | (entry.location ? kHasLocation : 0);
  const auto source = [](const std::optional<CodeParams>& params, const std::vector<int8_t>& codes,
                         uint32_t cluster, const RelevanceClusters& clusters) {
    if (!params) return CodeSource{};
    return CodeSource{
        &*params, codes.data(),
        cluster != RelevanceClusters::kNone ? cluster : clusters.Nearest(codes.data())};
  };
  const CodeSource text =
      source(entry.text_params, entry.text_codes, entry.text_cluster, text_clusters_);
  const CodeSource image =
      source(entry.image_params, entry.image_codes, entry.image_cluster, image_clusters_);
  const size_t chunk = chunks_.size() - 1;
  AppendSlot(*chunks_.back(), text_layout_, image_layout_, entry.event_id, entry.created_at,
             entry.last_accessed_at, flags, at.x, at.y, at.z, Intern(entry.place),
             Intern(entry.kind), names, text, image);
  const uint32_t global = Global(chunk, chunks_[chunk]->size() - 1);
  if (text.params) {
    text_clusters_.AddMember(text.cluster, global);
    ++text_rows_;
    MaybeTrain(text_modality());
  }
  if (image.params) {
    image_clusters_.AddMember(image.cluster, global);
    ++image_rows_;
    MaybeTrain(image_modality());
  }
  ++live_;
  ++slots_;
  if (entry.location) {
    IndexLocation(chunk, chunks_[chunk]->size() - 1);
  } else {
    ++live_without_location_;
  }
}

void EventIndex::MaybeTrain(const Modality& m) {
  if (!m.clusters->TrainingDue(*m.rows)) return;
  // An even sample of the rows, tombstones included (they still show where vectors lie).
  const uint64_t wanted = std::min<uint64_t>(m.clusters->SampleSize(), *m.rows);
  const uint64_t stride = std::max<uint64_t>(1, *m.rows / wanted);
  std::vector<RelevanceClusters::SampleRow> sample;
  uint64_t position = 0;
  const size_t bytes = m.layout->code_bytes();
  for (const std::unique_ptr<Chunk>& chunk : chunks_) {
    const Codes& codes = (*chunk).*m.codes;
    for (size_t row = 0; row < codes.params.size(); ++row, ++position) {
      if (position % stride == 0 && sample.size() < wanted) {
        sample.push_back({codes.codes.data() + row * bytes, &codes.params[row]});
      }
    }
  }
  m.clusters->Train(sample, *m.rows);
  // Rows appended before the first training join its clusters now; every later row got one
  // when it was appended.
  if (m.clusters->generations() != 1) return;
  for (size_t c = 0; c < chunks_.size(); ++c) {
    Chunk& chunk = *chunks_[c];
    const Codes& codes = chunk.*m.codes;
    std::vector<uint32_t>& clusters = chunk.*m.cluster;
    const std::vector<uint32_t>& rows = chunk.*m.row;
    for (uint32_t s = 0; s < chunk.size(); ++s) {
      if (rows[s] == kNoRow || clusters[s] != RelevanceClusters::kNone) continue;
      clusters[s] = m.clusters->Nearest(codes.codes.data() + rows[s] * bytes);
      m.clusters->AddMember(clusters[s], Global(c, s));
      if (!(chunk.flags[s] & kLive)) m.clusters->RemoveMember(clusters[s]);
    }
  }
}

void EventIndex::IndexLocation(size_t chunk, uint32_t slot) {
  const Chunk& c = *chunks_[chunk];
  const Vec3 p{c.x[slot], c.y[slot], c.z[slot]};
  GridCell& cell = grid_[CellKey(CellCoordinate(p.x), CellCoordinate(p.y))];
  if (cell.slots.empty()) cell.min = cell.max = p;
  cell.slots.push_back(Global(chunk, slot));
  cell.min = Vec3{std::min(cell.min.x, p.x), std::min(cell.min.y, p.y), std::min(cell.min.z, p.z)};
  cell.max = Vec3{std::max(cell.max.x, p.x), std::max(cell.max.y, p.y), std::max(cell.max.z, p.z)};
  if (!has_box_) {
    box_min_ = box_max_ = p;
    has_box_ = true;
    return;
  }
  box_min_ = Vec3{std::min(box_min_.x, p.x), std::min(box_min_.y, p.y), std::min(box_min_.z, p.z)};
  box_max_ = Vec3{std::max(box_max_.x, p.x), std::max(box_max_.y, p.y), std::max(box_max_.z, p.z)};
}

const EventIndex::GridCell* EventIndex::Cell(int64_t cx, int64_t cy) const {
  const auto it = grid_.find(CellKey(cx, cy));
  return it == grid_.end() ? nullptr : &it->second;
}

std::optional<std::pair<size_t, uint32_t>> EventIndex::Find(uint64_t event_id) const {
  // Chunks are in id order: the last chunk whose first id is <= event_id.
  const auto it = std::upper_bound(
      chunks_.begin(), chunks_.end(), event_id,
      [](uint64_t id, const std::unique_ptr<Chunk>& c) { return id < c->ids.front(); });
  if (it == chunks_.begin()) return std::nullopt;
  const Chunk& chunk = **(it - 1);
  const auto pos = std::lower_bound(chunk.ids.begin(), chunk.ids.end(), event_id);
  if (pos == chunk.ids.end() || *pos != event_id) return std::nullopt;
  return std::pair{static_cast<size_t>(it - 1 - chunks_.begin()),
                   static_cast<uint32_t>(pos - chunk.ids.begin())};
}

bool EventIndex::Remove(uint64_t event_id) {
  const auto found = Find(event_id);
  if (!found) return false;
  Chunk& chunk = *chunks_[found->first];
  uint8_t& flags = chunk.flags[found->second];
  if (!(flags & kLive)) return false;
  flags &= static_cast<uint8_t>(~kLive);
  if (!(flags & kHasLocation)) --live_without_location_;
  text_clusters_.RemoveMember(chunk.text_cluster[found->second]);
  image_clusters_.RemoveMember(chunk.image_cluster[found->second]);
  --chunk.live;
  --live_;
  return true;
}

bool EventIndex::Touch(uint64_t event_id, TimeMicros time) {
  const auto found = Find(event_id);
  if (!found) return false;
  Chunk& chunk = *chunks_[found->first];
  if (!(chunk.flags[found->second] & kLive)) return false;
  chunk.last_accessed_at[found->second] = time;
  touched_.push_back(Global(found->first, found->second));
  if (touched_.size() > kTouchedKept) touched_.pop_front();
  return true;
}

void EventIndex::MaybeCompact() {
  const uint64_t dead = slots_ - live_;
  if (dead < kChunkEvents / 4 || dead * 4 < slots_) return;
  std::vector<std::unique_ptr<Chunk>> old = std::move(chunks_);
  chunks_.clear();
  grid_.clear();
  touched_.clear();  // slot numbers change
  text_clusters_.ClearMembers();
  image_clusters_.ClearMembers();
  has_box_ = false;
  for (const std::unique_ptr<Chunk>& from : old) {
    for (uint32_t s = 0; s < from->size(); ++s) {
      if (!(from->flags[s] & kLive)) continue;
      if (chunks_.empty() || chunks_.back()->size() == kChunkEvents) {
        chunks_.push_back(std::make_unique<Chunk>());
      }
      const std::span<const uint32_t> names(from->names.data() + from->names_begin[s],
                                            from->names_begin[s + 1] - from->names_begin[s]);
      AppendSlot(*chunks_.back(), text_layout_, image_layout_, from->ids[s], from->created_at[s],
                 from->last_accessed_at[s], from->flags[s], from->x[s], from->y[s], from->z[s],
                 from->place[s], from->kind[s], names,
                 SourceOf(from->text, text_layout_, from->text_row[s], from->text_cluster[s]),
                 SourceOf(from->image, image_layout_, from->image_row[s], from->image_cluster[s]));
      const uint32_t global = Global(chunks_.size() - 1, chunks_.back()->size() - 1);
      text_clusters_.AddMember(from->text_cluster[s], global);
      image_clusters_.AddMember(from->image_cluster[s], global);
      if (from->flags[s] & kHasLocation)
        IndexLocation(chunks_.size() - 1, chunks_.back()->size() - 1);
    }
  }
  slots_ = live_;
}

EventIndex::CompiledFilter EventIndex::Compile(const EventFilter& filter) const {
  CompiledFilter c;
  c.created = filter.created;
  const auto translate = [&](const std::vector<std::string>& in, std::vector<uint32_t>& out,
                             bool& active) {
    mu_.AssertReaderHeld();  // by Compile's caller
    active = !in.empty();
    for (const std::string& s : in) {
      const uint32_t id = Lookup(s);
      if (id != kNoString && !Contains(out, id)) out.push_back(id);
    }
    // A list of values no event has matches no event.
    if (active && out.empty()) c.matches_nothing = true;
  };
  translate(filter.places, c.places, c.filter_places);
  translate(filter.kinds, c.kinds, c.filter_kinds);
  translate(filter.names, c.names, c.filter_names);
  return c;
}

bool EventIndex::Matches(const CompiledFilter& f, const Chunk& chunk, uint32_t slot) {
  if (!InCreatedRange(chunk.created_at[slot], f.created)) return false;
  if (f.filter_places && !Contains(f.places, chunk.place[slot])) return false;
  if (f.filter_kinds && !Contains(f.kinds, chunk.kind[slot])) return false;
  if (f.filter_names) {
    bool any = false;
    for (uint32_t i = chunk.names_begin[slot]; i < chunk.names_begin[slot + 1] && !any; ++i) {
      any = Contains(f.names, chunk.names[i]);
    }
    if (!any) return false;
  }
  return true;
}

std::optional<Bounds> Level2Relevance(const EventIndex& index, size_t chunk, uint32_t slot,
                                      const CodeQuery* text, const CodeQuery* image)
    ABSL_SHARED_LOCKS_REQUIRED(index.mutex()) {
  const EventIndex::Chunk& c = index.chunk(chunk);
  Bounds sum;
  int shared = 0;
  const auto add = [&](const CodeQuery* query, const EventIndex::Codes& codes, uint32_t row,
                       const CodeLayout& layout) {
    if (query == nullptr || row == EventIndex::kNoRow) return;
    const Bounds b =
        Level2Bounds(*query, codes.params[row], codes.codes.data() + row * layout.code_bytes());
    sum.lo += b.lo;
    sum.hi += b.hi;
    ++shared;
  };
  add(text, c.text, c.text_row[slot], index.text_layout());
  add(image, c.image, c.image_row[slot], index.image_layout());
  if (shared == 0) return std::nullopt;
  return Bounds{sum.lo / shared, sum.hi / shared};
}

}  // namespace ella::engine
