// ella-cluster-bench: the approximate mode's spherical k-means (RelevanceClusters::Train, int8
// assignment kernel) beside FAISS's (faiss::Clustering, spherical, BLAS assignment) on the same
// sample, with the same k and iterations: training time and the quality of the partition.
//
// Quality is measured the same way for both: every point goes to its nearest centroid, and the
// mean cosine of the points to the normalised mean of their cluster is reported (higher is
// tighter clusters); so is the share of points whose cluster holds their true mixture component's
// majority. The sample is a mixture of unit vectors around random centres, as many as clusters.
#include <faiss/Clustering.h>
#include <faiss/IndexFlat.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "episodic/relevance_clusters.h"
#include "index/vector_code.h"

namespace {

using ella::engine::CodeLayout;
using ella::engine::CodeParams;
using ella::engine::RelevanceClusters;
using Clock = std::chrono::steady_clock;

struct Sample {
  uint32_t dim = 0;
  std::vector<float> unit;  ///< n x dim
  std::vector<uint32_t> component;
  std::vector<int8_t> codes;  ///< n x padded_dim
  std::vector<CodeParams> params;
};

Sample MakeSample(uint32_t dim, uint32_t n, uint32_t components, double noise, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> gauss;
  std::vector<float> centres(size_t{components} * dim);
  for (float& c : centres) c = gauss(rng);
  Sample s;
  s.dim = dim;
  const CodeLayout layout(dim);
  s.unit.resize(size_t{n} * dim);
  s.codes.resize(size_t{n} * layout.code_bytes());
  for (uint32_t p = 0; p < n; ++p) {
    const uint32_t c = p % components;
    s.component.push_back(c);
    float* x = &s.unit[size_t{p} * dim];
    double norm = 0;
    for (uint32_t i = 0; i < dim; ++i) {
      x[i] = centres[size_t{c} * dim + i] / std::sqrt(static_cast<float>(dim)) +
             static_cast<float>(noise) * gauss(rng) / std::sqrt(static_cast<float>(dim));
      norm += double{x[i]} * x[i];
    }
    for (uint32_t i = 0; i < dim; ++i) x[i] = static_cast<float>(x[i] / std::sqrt(norm));
    s.params.push_back(
        ella::engine::EncodeVector(layout, {x, dim}, &s.codes[size_t{p} * layout.code_bytes()]));
  }
  return s;
}

struct Quality {
  double mean_cosine = 0;  ///< to the normalised mean of the point's cluster
  double purity = 0;       ///< points in a cluster whose majority component is theirs
};

Quality Measure(const Sample& s, const std::vector<uint32_t>& cluster, uint32_t k) {
  const uint32_t dim = s.dim;
  const size_t n = cluster.size();
  std::vector<double> sums(size_t{k} * dim, 0.0);
  std::vector<std::map<uint32_t, uint32_t>> votes(k);
  for (size_t p = 0; p < n; ++p) {
    for (uint32_t i = 0; i < dim; ++i) sums[size_t{cluster[p]} * dim + i] += s.unit[p * dim + i];
    ++votes[cluster[p]][s.component[p]];
  }
  std::vector<double> norms(k, 0.0);
  for (uint32_t c = 0; c < k; ++c) {
    for (uint32_t i = 0; i < dim; ++i)
      norms[c] += sums[size_t{c} * dim + i] * sums[size_t{c} * dim + i];
    norms[c] = std::sqrt(norms[c]);
  }
  Quality q;
  for (size_t p = 0; p < n; ++p) {
    const uint32_t c = cluster[p];
    double dot = 0;
    for (uint32_t i = 0; i < dim; ++i) dot += sums[size_t{c} * dim + i] * s.unit[p * dim + i];
    q.mean_cosine += norms[c] > 0 ? dot / norms[c] : 0;
  }
  for (const auto& v : votes) {
    uint32_t best = 0;
    for (const auto& [component, count] : v) best = std::max(best, count);
    q.purity += best;
  }
  q.mean_cosine /= static_cast<double>(n);
  q.purity /= static_cast<double>(n);
  return q;
}

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

std::vector<uint32_t> ParseList(const std::string& text) {
  std::vector<uint32_t> out;
  for (const absl::string_view part : absl::StrSplit(text, ',')) {
    uint32_t v = 0;
    if (!absl::SimpleAtoi(part, &v) || v == 0) {
      std::fprintf(stderr, "ella-cluster-bench: \"%s\" is not a list of positive integers\n",
                   text.c_str());
      std::exit(2);
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<uint32_t> dims = {384, 512, 1536};
  double noise = 1.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--dims" && i + 1 < argc) {
      dims = ParseList(argv[++i]);
    } else if (arg == "--noise" && i + 1 < argc && absl::SimpleAtod(argv[i + 1], &noise)) {
      ++i;
    } else {
      std::fprintf(stderr,
                   "Usage: ella-cluster-bench [--dims 384,512,1536] [--noise 1.0]\n"
                   "  trains the approximate mode's relevance clusters (k-means on int8 codes)\n"
                   "  and faiss::Clustering (spherical) on one sample per dimension with the\n"
                   "  engine's defaults (k 256, 16 rows per centroid, 6 iterations); prints\n"
                   "  training time, mean cosine to the cluster mean and purity.\n");
      return arg == "--help" ? 0 : 2;
    }
  }
  const RelevanceClusters::Config config;
  const uint32_t k = config.clusters_per_generation;
  const uint32_t n = k * config.sample_per_cluster;
  std::printf("| dim | method | train s | mean cosine | purity |\n|---:|---|---:|---:|---:|\n");
  for (const uint32_t dim : dims) {
    const Sample s = MakeSample(dim, n, k, noise, dim);
    const CodeLayout layout(dim);
    {
      RelevanceClusters clusters(layout, config);
      std::vector<RelevanceClusters::SampleRow> rows;
      for (uint32_t p = 0; p < n; ++p) {
        rows.push_back({&s.codes[size_t{p} * layout.code_bytes()], &s.params[p]});
      }
      const Clock::time_point start = Clock::now();
      clusters.Train(rows, n);
      const double train_s = Seconds(start);
      std::vector<uint32_t> assigned(n);
      for (uint32_t p = 0; p < n; ++p) {
        assigned[p] = clusters.Nearest(&s.codes[size_t{p} * layout.code_bytes()]);
      }
      const Quality q = Measure(s, assigned, k);
      std::printf("| %u | engine (int8 codes) | %.3f | %.4f | %.3f |\n", dim, train_s,
                  q.mean_cosine, q.purity);
    }
    {
      faiss::ClusteringParameters cp;
      cp.niter = static_cast<int>(config.iterations);
      cp.spherical = true;
      cp.min_points_per_centroid = 1;  // the engine trains on 16 per centroid, as here
      cp.max_points_per_centroid = static_cast<int>(config.sample_per_cluster);
      cp.verbose = false;
      faiss::Clustering clustering(static_cast<int>(dim), static_cast<int>(k), cp);
      faiss::IndexFlatIP index(static_cast<faiss::Index::idx_t>(dim));
      const Clock::time_point start = Clock::now();
      clustering.train(n, s.unit.data(), index);
      const double train_s = Seconds(start);
      std::vector<float> distances(n);
      std::vector<faiss::Index::idx_t> labels(n);
      index.search(n, s.unit.data(), 1, distances.data(), labels.data());
      const std::vector<uint32_t> assigned(labels.begin(), labels.end());
      const Quality q = Measure(s, assigned, k);
      std::printf("| %u | faiss::Clustering (float32) | %.3f | %.4f | %.3f |\n", dim, train_s,
                  q.mean_cosine, q.purity);
    }
    std::fflush(stdout);
  }
  return 0;
}
