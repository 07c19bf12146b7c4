#include "float_scan.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "ella/base/status_macros.h"
#include "ella/engine/core/text_embedder.h"
#include "ella/perception/image_descriptor.h"

namespace ella::tools::bench {
namespace {

constexpr size_t kListPage = 4096;

/// Eight independent partial sums so the compiler can keep them in SIMD lanes.
float Dot(const float* a, const float* b, size_t n) {
  float partial[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    for (size_t j = 0; j < 8; ++j) partial[j] += a[i + j] * b[i + j];
  }
  float sum = 0;
  for (; i < n; ++i) sum += a[i] * b[i];
  for (float p : partial) sum += p;
  return sum;
}

void AppendNormalised(const std::vector<float>& v, size_t dim, std::vector<float>& out) {
  double norm = 0;
  for (float x : v) norm += static_cast<double>(x) * x;
  const float inv = norm > 0 ? static_cast<float>(1.0 / std::sqrt(norm)) : 0.0f;
  for (size_t i = 0; i < dim; ++i) out.push_back(i < v.size() ? v[i] * inv : 0.0f);
}

}  // namespace

absl::StatusOr<FloatScanBaseline> FloatScanBaseline::Load(engine::Engine& engine,
                                                          const std::string& agent) {
  ASSIGN_OR_RETURN(engine::AgentInfo info, engine.agents().Get(agent));
  FloatScanBaseline scan;
  scan.text_dim_ = info.embedding.text_dim;
  scan.image_dim_ = info.embedding.image_dim;
  uint64_t after = 0;
  while (true) {
    ASSIGN_OR_RETURN(engine::EpisodicStore::ListPage page,
                     engine.episodic().ListEvents(agent, {}, after, kListPage));
    for (const engine::Event& e : page.events) {
      scan.ids_.push_back(e.event_id);
      scan.last_accessed_.push_back(e.last_accessed_at);
      scan.has_location_.push_back(e.location.has_value());
      scan.x_.push_back(e.location ? e.location->x : 0);
      scan.y_.push_back(e.location ? e.location->y : 0);
      scan.z_.push_back(e.location ? e.location->z : 0);
      scan.has_text_.push_back(!e.text_embedding.empty());
      scan.has_image_.push_back(!e.image_embedding.empty());
      AppendNormalised(e.text_embedding, scan.text_dim_, scan.text_);
      AppendNormalised(e.image_embedding, scan.image_dim_, scan.image_);
    }
    if (!page.resume_after) break;
    after = *page.resume_after;
  }
  return scan;
}

absl::StatusOr<std::vector<uint64_t>> FloatScanBaseline::Retrieve(
    const engine::RetrievalQuery& query, size_t threads) const {
  std::vector<float> text_query, image_query;
  if (!query.text_embedding.empty()) {
    AppendNormalised(query.text_embedding, text_dim_, text_query);
  } else if (!query.text.empty()) {
    AppendNormalised(engine::HashedTextEmbedder(text_dim_).Embed(query.text), text_dim_,
                     text_query);
  }
  if (!query.image_embedding.empty()) {
    AppendNormalised(query.image_embedding, image_dim_, image_query);
  } else if (!query.image.empty()) {
    ASSIGN_OR_RETURN(std::vector<float> d, perception::DescribeImage(query.image, 1u << 26));
    AppendNormalised(d, image_dim_, image_query);
  }
  const size_t n = ids_.size();
  const bool use_prox = query.location.has_value();
  const bool use_rel = !text_query.empty() || !image_query.empty();
  const engine::RetrievalParams& p = query.params;
  std::vector<double> prox(n), rel(n), rec(n);
  const auto scan_range = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      if (use_prox && has_location_[i]) {
        const double dx = x_[i] - query.location->x, dy = y_[i] - query.location->y,
                     dz = z_[i] - query.location->z;
        prox[i] = 1.0 / (std::sqrt(dx * dx + dy * dy + dz * dz) + p.epsilon_m);
      }
      if (use_rel) {
        float sum = 0;
        int shared = 0;
        if (!text_query.empty() && has_text_[i]) {
          sum += Dot(text_query.data(), &text_[i * text_dim_], text_dim_);
          ++shared;
        }
        if (!image_query.empty() && has_image_[i]) {
          sum += Dot(image_query.data(), &image_[i * image_dim_], image_dim_);
          ++shared;
        }
        rel[i] = shared == 0 ? 0.0 : sum / shared;
      }
      const double hours =
          std::max<double>(0.0, static_cast<double>(query.time - last_accessed_[i])) /
          engine::kMicrosPerHour;
      rec[i] = std::exp(-p.recency_decay_per_hour * hours);
    }
  };
  std::vector<std::thread> helpers;
  const size_t per_thread = (n + threads - 1) / std::max<size_t>(1, threads);
  for (size_t t = 1; t < threads; ++t) {
    helpers.emplace_back(scan_range, std::min(n, t * per_thread),
                         std::min(n, (t + 1) * per_thread));
  }
  scan_range(0, std::min(n, per_thread));
  for (std::thread& h : helpers) h.join();
  const auto normaliser = [](const std::vector<double>& v) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    const double min = v.empty() ? 0 : *lo, max = v.empty() ? 0 : *hi;
    return [min, max](double x) { return max == min ? 0.5 : (x - min) / (max - min); };
  };
  const auto np = normaliser(prox), nr = normaliser(rel), nc = normaliser(rec);
  const double weight_sum =
      (use_prox ? p.proximity_weight : 0) + (use_rel ? p.relevance_weight : 0) + p.recency_weight;
  std::vector<double> score(n);
  for (size_t i = 0; i < n; ++i) {
    score[i] = ((use_prox ? p.proximity_weight * np(prox[i]) : 0) +
                (use_rel ? p.relevance_weight * nr(rel[i]) : 0) + p.recency_weight * nc(rec[i])) /
               weight_sum;
  }
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  const size_t k = std::min<size_t>(query.top_k, n);
  std::partial_sort(order.begin(), order.begin() + static_cast<ptrdiff_t>(k), order.end(),
                    [&](size_t a, size_t b) {
                      return score[a] != score[b] ? score[a] > score[b] : ids_[a] > ids_[b];
                    });
  std::vector<uint64_t> top;
  for (size_t i = 0; i < k; ++i) top.push_back(ids_[order[i]]);
  return top;
}

}  // namespace ella::tools::bench
