#pragma once

#include <functional>
#include <span>
#include <vector>

#include "absl/status/status.h"
#include "ella/engine/episodic/retrieval.h"
#include "ella/memory/storage/records.pb.h"
#include "episodic/event_reader.h"

namespace ella::engine {

/// The candidates of one retrieval as the reference scorer reads them: id, last access, location
/// and the embeddings the query needs. Embeddings are copied into one arena per modality, and
/// the arenas are per-thread scratch kept between queries: a fresh 10k x 384-d arena costs more
/// in page faults than the scan itself. One CandidateSet per thread at a time.
class CandidateSet {
 public:
  /// Scratch above this many bytes is returned to the allocator after the query instead of
  /// kept: 256 MiB holds the vectors of 160k events at 384 dimensions.
  static constexpr size_t kMaxRetainedScratchBytes = 256u << 20;

  /// `expected_candidates` sizes the arenas up front (the agent's event count).
  CandidateSet(bool with_text, uint32_t text_dim, bool with_image, uint32_t image_dim,
               size_t expected_candidates);
  ~CandidateSet();
  CandidateSet(const CandidateSet&) = delete;
  CandidateSet& operator=(const CandidateSet&) = delete;

  /// Reads every event that `accept` takes, from the reader's snapshot, in id order; asks
  /// `interrupted` (when set) every few thousand events and stops with its status.
  absl::Status Load(EventReader& reader,
                    const std::function<bool(const ella::memory::storage::EventRecord&)>& accept,
                    const std::function<absl::Status()>& interrupted = {});

  size_t size() const;
  /// Valid while this set lives.
  std::span<const ScoringCandidate> View() const;

  struct Scratch;

 private:
  bool with_text_;
  bool with_image_;
  Scratch& scratch_;
};

}  // namespace ella::engine
