#include "candidate_set.h"

namespace ella::engine {

struct CandidateSet::Scratch {
  struct VectorRef {
    size_t offset = 0;
    size_t size = 0;
  };
  std::vector<float> text_arena, image_arena;
  std::vector<VectorRef> text_refs, image_refs;
  std::vector<ScoringCandidate> scoring;
  bool in_use = false;

  void Clear() {
    text_arena.clear();
    image_arena.clear();
    text_refs.clear();
    image_refs.clear();
    scoring.clear();
  }
  size_t CapacityBytes() const {
    return (text_arena.capacity() + image_arena.capacity()) * sizeof(float) +
           (text_refs.capacity() + image_refs.capacity()) * sizeof(VectorRef) +
           scoring.capacity() * sizeof(ScoringCandidate);
  }
};

namespace {

CandidateSet::Scratch& ThreadScratch() {
  thread_local CandidateSet::Scratch scratch;
  return scratch;
}

absl::Status Append(EventReader& reader, uint64_t event_id, keys::Modality modality,
                    std::vector<float>& arena, CandidateSet::Scratch::VectorRef& ref) {
  ref.offset = arena.size();
  absl::Status status = reader.AppendVector(event_id, modality, arena);
  ref.size = arena.size() - ref.offset;
  return status;
}

}  // namespace

CandidateSet::CandidateSet(bool with_text, bool with_image)
    : with_text_(with_text), with_image_(with_image), scratch_(ThreadScratch()) {
  // Two live sets on one thread would share the arenas.
  if (scratch_.in_use) std::abort();
  scratch_.in_use = true;
  scratch_.Clear();
}

CandidateSet::~CandidateSet() {
  scratch_.Clear();
  if (scratch_.CapacityBytes() > kMaxRetainedScratchBytes) scratch_ = Scratch();
  scratch_.in_use = false;
}

size_t CandidateSet::size() const { return scratch_.scoring.size(); }

std::span<const ScoringCandidate> CandidateSet::View() const { return scratch_.scoring; }

absl::Status CandidateSet::Load(
    EventReader& reader,
    const std::function<bool(const ella::memory::storage::EventRecord&)>& accept) {
  Scratch& s = scratch_;
  absl::Status read_status;
  absl::Status scan = reader.Scan(0, [&](const EventReader::ScanItem& item) {
    const ella::memory::storage::EventRecord& record = *item.record;
    if (!accept(record)) return true;
    ScoringCandidate& c = s.scoring.emplace_back();
    c.event_id = item.event_id;
    c.last_accessed_at = item.last_accessed_at;
    if (record.has_location()) c.location = Vec3{record.x(), record.y(), record.z()};
    Scratch::VectorRef& text = s.text_refs.emplace_back();
    Scratch::VectorRef& image = s.image_refs.emplace_back();
    if (with_text_ && record.has_text_embedding()) {
      read_status.Update(Append(reader, item.event_id, keys::Modality::kText, s.text_arena, text));
    }
    if (with_image_ && record.has_image_embedding()) {
      read_status.Update(
          Append(reader, item.event_id, keys::Modality::kImage, s.image_arena, image));
    }
    return read_status.ok();
  });
  if (!scan.ok()) return scan;
  if (!read_status.ok()) return read_status;
  // The arenas are final now: point the candidates into them.
  for (size_t i = 0; i < s.scoring.size(); ++i) {
    s.scoring[i].text_embedding = {s.text_arena.data() + s.text_refs[i].offset,
                                   s.text_refs[i].size};
    s.scoring[i].image_embedding = {s.image_arena.data() + s.image_refs[i].offset,
                                    s.image_refs[i].size};
  }
  return absl::OkStatus();
}

}  // namespace ella::engine
