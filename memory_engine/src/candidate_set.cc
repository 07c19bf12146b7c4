#include "candidate_set.h"

namespace ella::engine {

absl::Status CandidateSet::Append(EventReader& reader, uint64_t event_id, keys::Modality modality,
                                  std::vector<float>& arena, VectorRef& ref) {
  ref.offset = arena.size();
  absl::Status status = reader.AppendVector(event_id, modality, arena);
  ref.size = arena.size() - ref.offset;
  return status;
}

absl::Status CandidateSet::Load(
    EventReader& reader,
    const std::function<bool(const ella::memory::storage::EventRecord&)>& accept) {
  absl::Status read_status;
  absl::Status scan = reader.Scan(0, [&](const EventReader::ScanItem& item) {
    const ella::memory::storage::EventRecord& record = *item.record;
    if (!accept(record)) return true;
    ScoringCandidate& c = scoring_.emplace_back();
    c.event_id = item.event_id;
    c.last_accessed_at = item.last_accessed_at;
    if (record.has_location()) c.location = Vec3{record.x(), record.y(), record.z()};
    VectorRef& text = text_refs_.emplace_back();
    VectorRef& image = image_refs_.emplace_back();
    if (with_text_ && record.has_text_embedding()) {
      read_status.Update(Append(reader, item.event_id, keys::Modality::kText, text_arena_, text));
    }
    if (with_image_ && record.has_image_embedding()) {
      read_status.Update(
          Append(reader, item.event_id, keys::Modality::kImage, image_arena_, image));
    }
    return read_status.ok();
  });
  if (!scan.ok()) return scan;
  if (!read_status.ok()) return read_status;
  // The arenas are final now: point the candidates into them.
  for (size_t i = 0; i < scoring_.size(); ++i) {
    scoring_[i].text_embedding = {text_arena_.data() + text_refs_[i].offset, text_refs_[i].size};
    scoring_[i].image_embedding = {image_arena_.data() + image_refs_[i].offset,
                                   image_refs_[i].size};
  }
  return absl::OkStatus();
}

}  // namespace ella::engine
