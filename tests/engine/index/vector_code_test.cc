#include "index/vector_code.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "ella/engine/episodic/retrieval.h"
#include "index/code_kernels.h"

namespace ella::engine {
namespace {

std::vector<float> RandomVector(std::mt19937& rng, uint32_t dim, int shape) {
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::vector<float> v(dim);
  switch (shape) {
    case 0:  // dense gaussian
      for (float& x : v) x = gauss(rng);
      break;
    case 1:  // one-hot plus a constant: a single large value
      for (float& x : v) x = 0.25f;
      v[rng() % dim] = 7.0f;
      break;
    case 2:  // constant: the 4-bit step is zero
      for (float& x : v) x = -0.5f;
      break;
    case 3:  // huge magnitudes: max - min overflows float
      for (float& x : v) x = (rng() % 2 ? 1.0f : -1.0f) * 3e38f;
      break;
    default:  // tiny magnitudes, sparse
      for (float& x : v) x = (rng() % 4 == 0) ? gauss(rng) * 1e-30f : 0.0f;
      v[0] = 1e-30f;
      break;
  }
  return v;
}

/// Both brackets of cos(q, x), through the kernels the search uses.
std::pair<Bounds, Bounds> Brackets(const CodeLayout& layout, const std::vector<float>& x,
                                   const std::vector<float>& q) {
  std::vector<int8_t> codes(layout.code_bytes());
  const CodeParams params = EncodeVector(layout, x, codes.data());
  const CodeQuery query(layout, q);
  int32_t dot = 0;
  const uint32_t row = 0;
  kernels::Int8DotBatch()(codes.data(), layout.code_bytes(), &row, 1, query.quantized.data(),
                          layout.padded_dim, &dot);
  return {Level1Bounds(query, params, dot), Level2Bounds(query, params, codes.data())};
}

TEST(VectorCodeTest, BoundsContainTheReferenceCosine) {
  std::mt19937 rng(7);
  for (uint32_t dim : {1u, 16u, 48u, 64u, 100u, 384u, 1536u}) {
    const CodeLayout layout(dim);
    ASSERT_EQ(layout.padded_dim % kernels::kBlockDims, 0u);
    for (int trial = 0; trial < 60; ++trial) {
      const std::vector<float> x = RandomVector(rng, dim, trial % 5);
      const std::vector<float> q = RandomVector(rng, dim, (trial / 5) % 5);
      const double cosine = CosineSimilarity(q, x);
      const auto [level1, level2] = Brackets(layout, x, q);
      EXPECT_LE(level1.lo, cosine) << "dim " << dim << " trial " << trial;
      EXPECT_GE(level1.hi, cosine) << "dim " << dim << " trial " << trial;
      EXPECT_LE(level2.lo, cosine) << "dim " << dim << " trial " << trial;
      EXPECT_GE(level2.hi, cosine) << "dim " << dim << " trial " << trial;
    }
  }
}

TEST(VectorCodeTest, BracketsAreNarrowForUnitGaussians) {
  std::mt19937 rng(11);
  const CodeLayout layout(1536);
  double width1 = 0, width2 = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const auto [b1, b2] = Brackets(layout, RandomVector(rng, 1536, 0), RandomVector(rng, 1536, 0));
    width1 += b1.hi - b1.lo;
    width2 += b2.hi - b2.lo;
  }
  // int8 codes of a 1536-d gaussian: about +-0.016 with the int8 query, +-0.008 with the float
  // query.
  EXPECT_LT(width1 / 20, 0.05);
  EXPECT_LT(width2, width1 * 0.75);
}

TEST(CodeKernelsTest, EveryPathOfThisCpuMatchesPortable) {
  const std::vector<kernels::KernelPath> paths = kernels::AvailablePaths();
  ASSERT_EQ(paths.front(), kernels::KernelPath::kPortable);
  std::mt19937 rng(3);
  // 96 and 1568 leave a half-width block for the 64-byte path; 5 and 9 rows leave rows after
  // the groups of four.
  for (uint32_t dim : {32u, 64u, 96u, 1536u, 1568u}) {
    constexpr size_t kRows = 9;
    std::vector<int8_t> codes(kRows * dim);
    std::vector<int8_t> query(dim);
    std::vector<float> fquery(dim);
    // The extremes the kernels promise to handle: +-127 everywhere saturates nothing.
    for (int8_t& c : codes) c = static_cast<int8_t>(static_cast<int>(rng() % 255) - 127);
    for (size_t i = 0; i < dim; ++i) codes[i] = 127;
    for (size_t i = dim; i < 2 * dim; ++i) codes[i] = -127;
    for (int8_t& q : query) q = static_cast<int8_t>(static_cast<int>(rng() % 255) - 127);
    query[0] = -127;
    std::normal_distribution<float> gauss;
    for (float& f : fquery) f = gauss(rng);
    for (const std::vector<uint32_t>& rows :
         {std::vector<uint32_t>{8, 0, 1, 3, 3}, std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6, 7, 8}}) {
      std::vector<int32_t> portable(rows.size());
      kernels::Int8DotBatchPortable(codes.data(), dim, rows.data(), rows.size(), query.data(), dim,
                                    portable.data());
      for (const kernels::KernelPath path : paths) {
        std::vector<int32_t> out(rows.size());
        kernels::Int8DotBatchFor(path)(codes.data(), dim, rows.data(), rows.size(), query.data(),
                                       dim, out.data());
        EXPECT_EQ(portable, out) << kernels::KernelPathName(path) << " dim " << dim;
      }
    }
    if (paths.size() > 1) {
      double magnitude = 0;
      for (uint32_t i = 0; i < dim; ++i) magnitude += std::abs(codes[i] * fquery[i]);
      EXPECT_NEAR(kernels::FloatDotPortable(codes.data(), fquery.data(), dim),
                  kernels::FloatDotAvx2(codes.data(), fquery.data(), dim),
                  kernels::FloatDotErrorFactor(dim) * magnitude);
    }
  }
}

TEST(CodeKernelsTest, TheActivePathIsOneThisCpuRuns) {
  const std::vector<kernels::KernelPath> paths = kernels::AvailablePaths();
  EXPECT_NE(std::find(paths.begin(), paths.end(), kernels::ActivePath()), paths.end())
      << kernels::KernelPathName(kernels::ActivePath());
}

}  // namespace
}  // namespace ella::engine
