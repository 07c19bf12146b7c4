#pragma once

// The vector-database way of answering the retrieval contract, for comparison in ella-bench: a
// FAISS index per modality over the unit vectors finds the events most relevant to the query,
// and the paper's formula ranks only that shortlist. Relevance alone picks who is looked at, so
// events that proximity and recency would rank high are missed; the bench shows how often.
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "float_scan.h"

namespace faiss {
struct Index;
}

namespace ella::tools::bench {

class FaissShortlist {
 public:
  enum class Kind {
    kFlat,    ///< IndexFlatIP: every vector, exact inner products
    kIvfSq8,  ///< IndexIVFScalarQuantizer, 8-bit codes: the lists nearest the query
    kHnsw,    ///< IndexHNSWFlat: a graph walk
  };
  struct Config {
    Kind kind = Kind::kFlat;
    size_t shortlist = 1000;  ///< events per modality taken from the index; the union is ranked
    size_t ivf_lists = 0;     ///< IVF lists; 0: √N (FAISS's guideline starts there)
    size_t ivf_probes = 16;   ///< IVF lists read per query
    int ivf_train_iterations = 10;  ///< k-means iterations of the IVF quantizer's training
    int hnsw_neighbours = 32;       ///< HNSW M: links per node
    int hnsw_ef_search = 128;  ///< HNSW candidates kept during a query (at least the shortlist)
  };

  /// Indexes every row of `data` that has each modality; `data` must outlive the result.
  static absl::StatusOr<std::unique_ptr<FaissShortlist>> Build(const FloatScanBaseline& data,
                                                               const Config& config);
  ~FaissShortlist();

  /// Top-k ids by the formula over the union of each modality's shortlist.
  absl::StatusOr<std::vector<uint64_t>> Retrieve(const engine::RetrievalQuery& query) const;

  double build_seconds() const { return build_seconds_; }
  /// "flat", "ivf-sq8" or "hnsw".
  static const char* KindName(Kind kind);

 private:
  struct Modality {
    std::unique_ptr<faiss::Index> index;
    std::vector<size_t> rows;  ///< FAISS label -> row of the baseline
  };
  FaissShortlist(const FloatScanBaseline& data, const Config& config)
      : data_(data), config_(config) {}
  absl::Status Index(Modality& modality, uint32_t dim, bool image);
  void Search(const Modality& modality, const Eigen::VectorXf& query,
              std::vector<size_t>& rows) const;

  const FloatScanBaseline& data_;
  Config config_;
  Modality text_, image_;
  double build_seconds_ = 0;
};

}  // namespace ella::tools::bench
