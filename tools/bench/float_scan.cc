#include "float_scan.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"
#include "ella/engine/core/text_embedder.h"
#include "ella/perception/image_descriptor.h"

namespace ella::tools::bench {
namespace {

constexpr size_t kListPage = 4096;

/// `v` scaled to unit length and padded or cut to `dim` (zeros when `v` is empty or zero).
Eigen::VectorXf Unit(const std::vector<float>& v, size_t dim) {
  Eigen::VectorXf out = Eigen::VectorXf::Zero(static_cast<Eigen::Index>(dim));
  for (size_t i = 0; i < std::min(dim, v.size()); ++i) out[static_cast<Eigen::Index>(i)] = v[i];
  const float norm = out.norm();
  if (norm > 0) out /= norm;
  return out;
}

/// Runs body(begin, end) over `threads` contiguous slices of [0, n).
template <typename Body>
void Split(size_t n, size_t threads, const Body& body) {
  threads = std::max<size_t>(1, std::min(threads, n));
  const size_t per = (n + threads - 1) / threads;
  std::vector<std::thread> helpers;
  for (size_t t = 1; t < threads; ++t) {
    helpers.emplace_back(body, t, std::min(n, t * per), std::min(n, (t + 1) * per));
  }
  body(size_t{0}, size_t{0}, std::min(n, per));
  for (std::thread& h : helpers) h.join();
}

}  // namespace

absl::StatusOr<FloatScanBaseline> FloatScanBaseline::Load(engine::Engine& engine,
                                                          const std::string& agent) {
  ASSIGN_OR_RETURN(engine::AgentInfo info, engine.agents().Get(agent));
  FloatScanBaseline scan;
  scan.text_dim_ = info.embedding.text_dim;
  scan.image_dim_ = info.embedding.image_dim;
  // Filled page by page: holding every event first as well would need the vectors twice (16 GB
  // at 1M paper-size events).
  const auto capacity = static_cast<Eigen::Index>(info.event_count);
  scan.x_.resize(capacity), scan.y_.resize(capacity), scan.z_.resize(capacity);
  scan.last_accessed_hours_.resize(capacity), scan.has_location_.resize(capacity);
  scan.has_text_.resize(capacity), scan.has_image_.resize(capacity);
  scan.text_.resize(capacity, scan.text_dim_);
  scan.image_.resize(capacity, scan.image_dim_);
  Eigen::Index i = 0;
  uint64_t after = 0;
  while (true) {
    ASSIGN_OR_RETURN(engine::EpisodicStore::ListPage page,
                     engine.episodic().ListEvents(agent, {}, after, kListPage));
    for (const engine::Event& e : page.events) {
      if (i == capacity) {
        return absl::FailedPreconditionError(
            absl::StrCat("agent ", agent, " gained events while the baseline was loading"));
      }
      scan.ids_.push_back(e.event_id);
      scan.last_accessed_hours_[i] =
          static_cast<double>(e.last_accessed_at) / static_cast<double>(engine::kMicrosPerHour);
      scan.has_location_[i] = e.location.has_value() ? 1.0 : 0.0;
      scan.x_[i] = e.location ? e.location->x : 0;
      scan.y_[i] = e.location ? e.location->y : 0;
      scan.z_[i] = e.location ? e.location->z : 0;
      scan.has_text_[i] = e.text_embedding.empty() ? 0.0f : 1.0f;
      scan.has_image_[i] = e.image_embedding.empty() ? 0.0f : 1.0f;
      scan.text_.row(i) = Unit(e.text_embedding, scan.text_dim_).transpose();
      scan.image_.row(i) = Unit(e.image_embedding, scan.image_dim_).transpose();
      ++i;
    }
    if (!page.resume_after) break;
    after = *page.resume_after;
  }
  if (i != capacity) {
    return absl::FailedPreconditionError(absl::StrCat(
        "agent ", agent, ": ", i, " events listed, ", capacity, " counted; was it written to?"));
  }
  return scan;
}

uint64_t FloatScanBaseline::bytes_per_query() const {
  // The matrices of the modalities some event has (a query of both reads both), then x, y, z,
  // last access and the three presence columns.
  const uint64_t dims = (with_text() > 0 ? text_dim_ : 0) + (with_image() > 0 ? image_dim_ : 0);
  return static_cast<uint64_t>(ids_.size()) *
         (dims * sizeof(float) + 5 * sizeof(double) + 2 * sizeof(float));
}

absl::StatusOr<FloatScanBaseline::QueryVectors> FloatScanBaseline::Prepare(
    const engine::RetrievalQuery& query) const {
  QueryVectors v;
  if (!query.text_embedding.empty()) {
    v.text = Unit(query.text_embedding, text_dim_);
  } else if (!query.text.empty()) {
    v.text = Unit(engine::HashedTextEmbedder(text_dim_).Embed(query.text), text_dim_);
  }
  if (!query.image_embedding.empty()) {
    v.image = Unit(query.image_embedding, image_dim_);
  } else if (!query.image.empty()) {
    ASSIGN_OR_RETURN(std::vector<float> d, perception::DescribeImage(query.image, 1u << 26));
    v.image = Unit(d, image_dim_);
  }
  return v;
}

std::vector<uint64_t> FloatScanBaseline::RankAmong(const engine::RetrievalQuery& query,
                                                   const QueryVectors& vectors,
                                                   const std::vector<size_t>& rows) const {
  const bool use_prox = query.location.has_value();
  const bool use_text = vectors.text.size() > 0, use_image = vectors.image.size() > 0;
  const engine::RetrievalParams& p = query.params;
  const double now_hours =
      static_cast<double>(query.time) / static_cast<double>(engine::kMicrosPerHour);
  const size_t m = rows.size();
  std::vector<double> prox(m), rel(m), rec(m);
  for (size_t j = 0; j < m; ++j) {
    const auto i = static_cast<Eigen::Index>(rows[j]);
    if (use_prox) {
      const double dx = x_[i] - query.location->x, dy = y_[i] - query.location->y,
                   dz = z_[i] - query.location->z;
      prox[j] = has_location_[i] / (std::sqrt(dx * dx + dy * dy + dz * dz) + p.epsilon_m);
    }
    float sum = 0, shared = 0;
    if (use_text) sum += text_.row(i).dot(vectors.text), shared += has_text_[i];
    if (use_image) sum += image_.row(i).dot(vectors.image), shared += has_image_[i];
    rel[j] = sum / std::max(shared, 1.0f);
    rec[j] =
        std::exp(-p.recency_decay_per_hour * std::max(0.0, now_hours - last_accessed_hours_[i]));
  }
  const auto normalised = [](std::vector<double>& v) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    const double min = v.empty() ? 0 : *lo, max = v.empty() ? 0 : *hi;
    for (double& x : v) x = max == min ? 0.5 : (x - min) / (max - min);
  };
  normalised(prox), normalised(rel), normalised(rec);
  const double wp = use_prox ? p.proximity_weight : 0,
               wr = use_text || use_image ? p.relevance_weight : 0, wc = p.recency_weight;
  std::vector<std::pair<double, uint64_t>> scored(m);
  for (size_t j = 0; j < m; ++j) {
    scored[j] = {(wp * prox[j] + wr * rel[j] + wc * rec[j]) / (wp + wr + wc), ids_[rows[j]]};
  }
  const size_t k = std::min<size_t>(query.top_k, m);
  std::partial_sort(scored.begin(), scored.begin() + static_cast<ptrdiff_t>(k), scored.end(),
                    std::greater<>());
  std::vector<uint64_t> ids;
  for (size_t j = 0; j < k; ++j) ids.push_back(scored[j].second);
  return ids;
}

absl::StatusOr<std::vector<uint64_t>> FloatScanBaseline::Retrieve(
    const engine::RetrievalQuery& query, size_t threads) const {
  ASSIGN_OR_RETURN(QueryVectors vectors, Prepare(query));
  const Eigen::VectorXf& text_query = vectors.text;
  const Eigen::VectorXf& image_query = vectors.image;
  const size_t n = ids_.size();
  const bool use_prox = query.location.has_value();
  const bool use_text = text_query.size() > 0, use_image = image_query.size() > 0;
  const bool use_rel = use_text || use_image;
  const engine::RetrievalParams& p = query.params;
  const double now_hours =
      static_cast<double>(query.time) / static_cast<double>(engine::kMicrosPerHour);

  // Pass 1, per slice: the raw criteria and their extremes.
  Eigen::ArrayXd prox(n), rel(n), rec(n);
  struct Extremes {
    double prox_min = INFINITY, prox_max = -INFINITY, rel_min = INFINITY, rel_max = -INFINITY,
           rec_min = INFINITY, rec_max = -INFINITY;
  };
  const size_t slices = std::max<size_t>(1, std::min(threads, n));
  std::vector<Extremes> extremes(slices);
  Split(n, threads, [&](size_t slice, size_t begin, size_t end) {
    if (begin >= end) return;
    const auto b = static_cast<Eigen::Index>(begin), len = static_cast<Eigen::Index>(end - begin);
    Extremes& e = extremes[slice];
    if (use_prox) {
      const Eigen::ArrayXd d2 = (x_.segment(b, len) - query.location->x).square() +
                                (y_.segment(b, len) - query.location->y).square() +
                                (z_.segment(b, len) - query.location->z).square();
      prox.segment(b, len) = has_location_.segment(b, len) / (d2.sqrt() + p.epsilon_m);
      e.prox_min = prox.segment(b, len).minCoeff(), e.prox_max = prox.segment(b, len).maxCoeff();
    }
    if (use_rel) {
      Eigen::ArrayXf sum = Eigen::ArrayXf::Zero(len), shared = Eigen::ArrayXf::Zero(len);
      if (use_text) {
        sum += (text_.middleRows(b, len) * text_query).array();
        shared += has_text_.segment(b, len);
      }
      if (use_image) {
        sum += (image_.middleRows(b, len) * image_query).array();
        shared += has_image_.segment(b, len);
      }
      rel.segment(b, len) = (sum / shared.max(1.0f)).cast<double>();
      e.rel_min = rel.segment(b, len).minCoeff(), e.rel_max = rel.segment(b, len).maxCoeff();
    }
    rec.segment(b, len) =
        (-p.recency_decay_per_hour * (now_hours - last_accessed_hours_.segment(b, len)).max(0.0))
            .exp();
    e.rec_min = rec.segment(b, len).minCoeff(), e.rec_max = rec.segment(b, len).maxCoeff();
  });
  Extremes all;
  for (const Extremes& e : extremes) {
    all.prox_min = std::min(all.prox_min, e.prox_min),
    all.prox_max = std::max(all.prox_max, e.prox_max);
    all.rel_min = std::min(all.rel_min, e.rel_min), all.rel_max = std::max(all.rel_max, e.rel_max);
    all.rec_min = std::min(all.rec_min, e.rec_min), all.rec_max = std::max(all.rec_max, e.rec_max);
  }
  // min-max as scale and offset; an even criterion normalises to 0.5.
  const auto affine = [](double min, double max) {
    return max == min ? std::pair{0.0, 0.5} : std::pair{1.0 / (max - min), -min / (max - min)};
  };
  const auto [ps, po] = affine(all.prox_min, all.prox_max);
  const auto [rs, ro] = affine(all.rel_min, all.rel_max);
  const auto [cs, co] = affine(all.rec_min, all.rec_max);
  const double wp = use_prox ? p.proximity_weight : 0, wr = use_rel ? p.relevance_weight : 0,
               wc = p.recency_weight, weights = wp + wr + wc;

  // Pass 2, per slice: scores and the slice's top k; then the best k of those.
  const size_t k = std::min<size_t>(query.top_k, n);
  std::vector<std::vector<size_t>> tops(slices);
  const auto better = [&](const Eigen::ArrayXd& score) {
    return [&](size_t a, size_t b) {
      return score[static_cast<Eigen::Index>(a)] != score[static_cast<Eigen::Index>(b)]
                 ? score[static_cast<Eigen::Index>(a)] > score[static_cast<Eigen::Index>(b)]
                 : ids_[a] > ids_[b];
    };
  };
  Eigen::ArrayXd score(n);
  Split(n, threads, [&](size_t slice, size_t begin, size_t end) {
    if (begin >= end) return;
    const auto b = static_cast<Eigen::Index>(begin), len = static_cast<Eigen::Index>(end - begin);
    Eigen::ArrayXd s = wc * (rec.segment(b, len) * cs + co);
    if (use_prox) s += wp * (prox.segment(b, len) * ps + po);
    if (use_rel) s += wr * (rel.segment(b, len) * rs + ro);
    score.segment(b, len) = s / weights;
    std::vector<size_t>& top = tops[slice];
    top.resize(end - begin);
    for (size_t i = begin; i < end; ++i) top[i - begin] = i;
    const size_t keep = std::min(k, top.size());
    std::nth_element(top.begin(), top.begin() + static_cast<ptrdiff_t>(keep), top.end(),
                     better(score));
    top.resize(keep);
  });
  std::vector<size_t> best;
  for (const std::vector<size_t>& top : tops) best.insert(best.end(), top.begin(), top.end());
  std::sort(best.begin(), best.end(), better(score));
  best.resize(std::min(k, best.size()));
  std::vector<uint64_t> ids;
  for (size_t i : best) ids.push_back(ids_[i]);
  return ids;
}

}  // namespace ella::tools::bench
