#pragma once

#include <functional>
#include <span>
#include <vector>

#include "absl/status/status.h"
#include "ella/engine/retrieval.h"
#include "ella/memory/storage/records.pb.h"
#include "event_reader.h"

namespace ella::engine {

/// The candidates of one retrieval as the reference scorer reads them: id, last access, location
/// and the embeddings the query needs. Embeddings are copied into one arena per modality, so a
/// query makes a handful of allocations however many events the agent has.
class CandidateSet {
 public:
  CandidateSet(bool with_text, bool with_image) : with_text_(with_text), with_image_(with_image) {}

  /// Reads every event that `accept` takes, from the reader's snapshot, in id order.
  absl::Status Load(EventReader& reader,
                    const std::function<bool(const ella::memory::storage::EventRecord&)>& accept);

  size_t size() const { return scoring_.size(); }
  /// Valid while this set lives.
  std::span<const ScoringCandidate> View() const { return scoring_; }

 private:
  struct VectorRef {
    size_t offset = 0;
    size_t size = 0;
  };
  absl::Status Append(EventReader& reader, uint64_t event_id, keys::Modality modality,
                      std::vector<float>& arena, VectorRef& ref);

  bool with_text_;
  bool with_image_;
  std::vector<float> text_arena_, image_arena_;
  std::vector<VectorRef> text_refs_, image_refs_;
  std::vector<ScoringCandidate> scoring_;
};

}  // namespace ella::engine
