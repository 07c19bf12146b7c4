#include "episodic/candidate_set.h"

#include <algorithm>
#include <cstring>
#include <memory>

#include "ella/base/status_macros.h"

namespace ella::engine {
// Named, not anonymous: CandidateSet::Scratch, which has external linkage, holds FloatArenas.
namespace candidate_set_internal {

/// Growable float storage that is never zero-filled: every value is copied in once.
class FloatArena {
 public:
  size_t size() const { return size_; }
  size_t capacity() const { return capacity_; }
  const float* data() const { return data_.get(); }
  void clear() { size_ = 0; }
  void Reserve(size_t capacity) {
    if (capacity <= capacity_) return;
    std::unique_ptr<float[]> bigger(new float[capacity]);
    if (size_ > 0) std::memcpy(bigger.get(), data_.get(), size_ * sizeof(float));
    data_ = std::move(bigger);
    capacity_ = capacity;
  }
  void AppendBytes(const char* bytes, size_t count) {
    const size_t floats = count / sizeof(float);
    if (size_ + floats > capacity_) Reserve(std::max(2 * capacity_, size_ + floats));
    std::memcpy(data_.get() + size_, bytes, count);
    size_ += floats;
  }

 private:
  std::unique_ptr<float[]> data_;
  size_t size_ = 0;
  size_t capacity_ = 0;
};

}  // namespace candidate_set_internal

using candidate_set_internal::FloatArena;

struct CandidateSet::Scratch {
  struct VectorRef {
    size_t offset = 0;
    size_t size = 0;
  };
  FloatArena text_arena, image_arena;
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
                    FloatArena& arena, CandidateSet::Scratch::VectorRef& ref) {
  ASSIGN_OR_RETURN(rocksdb::Slice bytes, reader.VectorBytes(event_id, modality));
  ref.offset = arena.size();
  arena.AppendBytes(bytes.data(), bytes.size());
  ref.size = arena.size() - ref.offset;
  return absl::OkStatus();
}

}  // namespace

CandidateSet::CandidateSet(bool with_text, uint32_t text_dim, bool with_image, uint32_t image_dim,
                           size_t expected_candidates)
    : with_text_(with_text), with_image_(with_image), scratch_(ThreadScratch()) {
  // Two live sets on one thread would share the arenas.
  if (scratch_.in_use) std::abort();
  scratch_.in_use = true;
  scratch_.Clear();
  // One allocation of the final size instead of repeated doubling and copying; beyond 1 GiB
  // the arena grows on demand, so a filter on a huge memory does not reserve it all.
  constexpr size_t kMaxReservedFloats = size_t{1} << 28;
  if (with_text) {
    scratch_.text_arena.Reserve(std::min(kMaxReservedFloats, expected_candidates * text_dim));
  }
  if (with_image) {
    scratch_.image_arena.Reserve(std::min(kMaxReservedFloats, expected_candidates * image_dim));
  }
  scratch_.scoring.reserve(expected_candidates);
  scratch_.text_refs.reserve(expected_candidates);
  scratch_.image_refs.reserve(expected_candidates);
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
    const std::function<bool(const ella::memory::storage::EventRecord&)>& accept,
    const std::function<absl::Status()>& interrupted) {
  Scratch& s = scratch_;
  absl::Status read_status;
  constexpr uint64_t kEventsBetweenChecks = 4096;
  uint64_t seen = 0;
  RETURN_IF_ERROR(reader.Scan(0, [&](const EventReader::ScanItem& item) {
    if (interrupted && ++seen % kEventsBetweenChecks == 0) {
      read_status.Update(interrupted());
      if (!read_status.ok()) return false;
    }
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
  }));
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
