#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/engine/engine.h"

namespace ella::tools::bench {

/// The baseline the fast paths must beat, written as a careful user would: the agent's memory
/// copied once into RAM with unit vectors as float32 matrices (one per modality), and per query
/// one matrix-vector product per modality (Eigen), the other criteria as vectorised array
/// expressions, min-max normalisation and nth_element for the top k; the rows are split over
/// `threads` threads. Bench-only: no filters, no last-access updates.
class FloatScanBaseline {
 public:
  /// Copies every event of the agent out of the engine.
  static absl::StatusOr<FloatScanBaseline> Load(engine::Engine& engine, const std::string& agent);

  /// The query's unit vectors (embedded with the built-in embedders when it has only text or
  /// an image); empty where the query lacks the modality.
  struct QueryVectors {
    Eigen::VectorXf text, image;
  };
  absl::StatusOr<QueryVectors> Prepare(const engine::RetrievalQuery& query) const;

  /// Top-k ids by the paper's formula, with float32 dot products for relevance.
  absl::StatusOr<std::vector<uint64_t>> Retrieve(const engine::RetrievalQuery& query,
                                                 size_t threads = 1) const;
  /// Top-k ids by the formula over `rows` only, normalised over them: what a user ranking a
  /// vector index's shortlist does.
  std::vector<uint64_t> RankAmong(const engine::RetrievalQuery& query, const QueryVectors& vectors,
                                  const std::vector<size_t>& rows) const;

  /// Row `i`'s unit text or image vector (text_dim or image_dim floats), and whether the event
  /// has it.
  const float* text_row(size_t i) const { return text_.row(static_cast<Eigen::Index>(i)).data(); }
  const float* image_row(size_t i) const { return image_.row(static_cast<Eigen::Index>(i)).data(); }
  bool has_text(size_t i) const { return has_text_[static_cast<Eigen::Index>(i)] > 0; }
  bool has_image(size_t i) const { return has_image_[static_cast<Eigen::Index>(i)] > 0; }

  /// What one query with text and image reads: the matrices and the criteria columns.
  uint64_t bytes_per_query() const;
  size_t size() const { return ids_.size(); }
  uint32_t text_dim() const { return text_dim_; }
  uint32_t image_dim() const { return image_dim_; }
  /// Events with a text or image vector.
  uint64_t with_text() const { return static_cast<uint64_t>(has_text_.sum()); }
  uint64_t with_image() const { return static_cast<uint64_t>(has_image_.sum()); }

 private:
  using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  uint32_t text_dim_ = 0, image_dim_ = 0;
  std::vector<uint64_t> ids_;
  Eigen::ArrayXd x_, y_, z_;
  Eigen::ArrayXd last_accessed_hours_;  ///< microseconds / 1h, so recency is one expression
  Eigen::ArrayXd has_location_;         ///< 1 or 0
  Eigen::ArrayXf has_text_, has_image_;
  Matrix text_, image_;  ///< unit rows; zero rows where absent
};

}  // namespace ella::tools::bench
