#include "faiss_shortlist.h"

#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>
#include <faiss/IndexScalarQuantizer.h>
#include <faiss/impl/FaissException.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"

namespace ella::tools::bench {
namespace {
using Label = faiss::Index::idx_t;  // FAISS 1.7.3 has no faiss::idx_t yet
}  // namespace

const char* FaissShortlist::KindName(Kind kind) {
  switch (kind) {
    case Kind::kFlat:
      return "flat";
    case Kind::kIvfSq8:
      return "ivf-sq8";
    case Kind::kHnsw:
    default:
      return "hnsw";
  }
}

FaissShortlist::~FaissShortlist() = default;

absl::StatusOr<std::unique_ptr<FaissShortlist>> FaissShortlist::Build(const FloatScanBaseline& data,
                                                                      const Config& config) {
  if (config.shortlist == 0) return absl::InvalidArgumentError("shortlist: must be at least 1");
  std::unique_ptr<FaissShortlist> built(new FaissShortlist(data, config));
  const auto start = std::chrono::steady_clock::now();
  RETURN_IF_ERROR(built->Index(built->text_, data.text_dim(), /*image=*/false));
  RETURN_IF_ERROR(built->Index(built->image_, data.image_dim(), /*image=*/true));
  built->build_seconds_ =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return built;
}

absl::Status FaissShortlist::Index(Modality& modality, uint32_t dim, bool image) {
  for (size_t i = 0; i < data_.size(); ++i)
    if (image ? data_.has_image(i) : data_.has_text(i)) modality.rows.push_back(i);
  const auto n = static_cast<Label>(modality.rows.size());
  if (n == 0 || dim == 0) return absl::OkStatus();
  const auto d = static_cast<int>(dim);
  // Rows go to FAISS in pieces: one copy of 1M paper-size vectors is gigabytes already.
  std::vector<float> piece;
  const auto gather = [&](size_t begin, size_t end, size_t stride) {
    piece.clear();
    for (size_t j = begin; j < end; j += stride) {
      const size_t i = modality.rows[j];
      const float* row = image ? data_.image_row(i) : data_.text_row(i);
      piece.insert(piece.end(), row, row + dim);
    }
    return static_cast<Label>(piece.size() / dim);
  };
  try {
    switch (config_.kind) {
      case Kind::kFlat:
        modality.index = std::make_unique<faiss::IndexFlatIP>(d);
        break;
      case Kind::kIvfSq8: {
        const size_t lists = std::max<size_t>(
            1, std::min<size_t>(
                   config_.ivf_lists > 0 ? config_.ivf_lists : static_cast<size_t>(std::sqrt(n)),
                   static_cast<size_t>(n)));
        auto ivf = std::make_unique<faiss::IndexIVFScalarQuantizer>(
            new faiss::IndexFlatIP(d), d, lists, faiss::ScalarQuantizer::QT_8bit,
            faiss::METRIC_INNER_PRODUCT);
        ivf->own_fields = true;
        ivf->nprobe = std::min(config_.ivf_probes, lists);
        ivf->cp.niter = config_.ivf_train_iterations;
        ivf->cp.max_points_per_centroid = 64;
        ivf->cp.min_points_per_centroid = 16;  // small N: no warning, √N lists of 16+ rows
        // Trained on 64 rows per list taken evenly over the whole memory (FAISS would take 256,
        // at random, from what it is given).
        const size_t stride = std::max<size_t>(1, modality.rows.size() / (64 * lists));
        const Label sample = gather(0, modality.rows.size(), stride);  // fills `piece` first
        ivf->train(sample, piece.data());
        modality.index = std::move(ivf);
        break;
      }
      case Kind::kHnsw: {
        auto hnsw = std::make_unique<faiss::IndexHNSWFlat>(d, config_.hnsw_neighbours,
                                                           faiss::METRIC_INNER_PRODUCT);
        hnsw->hnsw.efSearch = std::max(config_.hnsw_ef_search, static_cast<int>(config_.shortlist));
        modality.index = std::move(hnsw);
        break;
      }
    }
    constexpr size_t kPiece = 16384;
    for (size_t begin = 0; begin < modality.rows.size(); begin += kPiece) {
      const Label rows = gather(begin, std::min(modality.rows.size(), begin + kPiece), 1);
      modality.index->add(rows, piece.data());
    }
  } catch (const faiss::FaissException& e) {
    return absl::InternalError(absl::StrCat("FAISS ", KindName(config_.kind), ": ", e.what()));
  }
  return absl::OkStatus();
}

void FaissShortlist::Search(const Modality& modality, const Eigen::VectorXf& query,
                            std::vector<size_t>& rows) const {
  if (!modality.index || query.size() == 0) return;
  const auto k = static_cast<Label>(std::min(config_.shortlist, modality.rows.size()));
  std::vector<float> distances(k);
  std::vector<Label> labels(k);
  modality.index->search(1, query.data(), k, distances.data(), labels.data());
  for (Label label : labels)
    if (label >= 0) rows.push_back(modality.rows[static_cast<size_t>(label)]);
}

absl::StatusOr<std::vector<uint64_t>> FaissShortlist::Retrieve(
    const engine::RetrievalQuery& query) const {
  ASSIGN_OR_RETURN(FloatScanBaseline::QueryVectors vectors, data_.Prepare(query));
  std::vector<size_t> rows;
  try {
    Search(text_, vectors.text, rows);
    Search(image_, vectors.image, rows);
  } catch (const faiss::FaissException& e) {
    return absl::InternalError(absl::StrCat("FAISS ", KindName(config_.kind), ": ", e.what()));
  }
  std::sort(rows.begin(), rows.end());
  rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  return data_.RankAmong(query, vectors, rows);
}

}  // namespace ella::tools::bench
