#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/engine/engine.h"

namespace ella::tools::bench {

/// The comparison baseline the fast paths must beat: the agent's memory copied once into RAM as
/// float32 matrices (rows L2-normalised) and scanned in full for every query, the way a flat
/// vector index would. Bench-only: no filters, no last-access updates.
class FloatScanBaseline {
 public:
  /// Copies every event of the agent out of the engine.
  static absl::StatusOr<FloatScanBaseline> Load(engine::Engine& engine, const std::string& agent);

  /// Top-k ids by the paper's formula, with float32 dot products for relevance; the scan is
  /// split over `threads` threads.
  absl::StatusOr<std::vector<uint64_t>> Retrieve(const engine::RetrievalQuery& query,
                                                 size_t threads = 1) const;

  size_t size() const { return ids_.size(); }

 private:
  uint32_t text_dim_ = 0, image_dim_ = 0;
  std::vector<uint64_t> ids_;
  std::vector<int64_t> last_accessed_;
  std::vector<double> x_, y_, z_;
  std::vector<uint8_t> has_location_, has_text_, has_image_;
  std::vector<float> text_, image_;  ///< row-major, zero rows where absent
};

}  // namespace ella::tools::bench
