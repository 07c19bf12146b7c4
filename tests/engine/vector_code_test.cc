#include "vector_code.h"

#include <gtest/gtest.h>

#include <random>

#include "code_kernels.h"
#include "ella/engine/retrieval.h"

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

TEST(VectorCodeTest, BoundsContainTheReferenceCosine) {
  std::mt19937 rng(7);
  for (uint32_t dim : {1u, 16u, 48u, 64u, 100u, 384u, 1536u}) {
    const CodeLayout layout(dim);
    ASSERT_EQ(layout.padded_dim % kernels::kBlockDims, 0u);
    std::vector<uint8_t> nibbles(layout.nibble_bytes());
    std::vector<int8_t> residual(layout.residual_bytes());
    for (int trial = 0; trial < 60; ++trial) {
      const std::vector<float> x = RandomVector(rng, dim, trial % 5);
      const std::vector<float> q = RandomVector(rng, dim, (trial / 5) % 5);
      const CodeParams params = EncodeVector(layout, x, nibbles.data(), residual.data());
      const CodeQuery query(layout, q);
      int32_t dot = 0;
      const uint32_t row = 0;
      kernels::NibbleDotBatch()(nibbles.data(), layout.nibble_bytes(), &row, 1,
                                query.quantized.data(), layout.padded_dim, &dot);
      const double cosine = CosineSimilarity(q, x);
      const Bounds level1 = Level1Bounds(query, params, dot);
      const Bounds level2 = Level2Bounds(query, params, nibbles.data(), residual.data());
      EXPECT_LE(level1.lo, cosine) << "dim " << dim << " trial " << trial;
      EXPECT_GE(level1.hi, cosine) << "dim " << dim << " trial " << trial;
      EXPECT_LE(level2.lo, cosine) << "dim " << dim << " trial " << trial;
      EXPECT_GE(level2.hi, cosine) << "dim " << dim << " trial " << trial;
    }
  }
}

TEST(VectorCodeTest, LevelTwoIsMuchTighterThanLevelOne) {
  std::mt19937 rng(11);
  const CodeLayout layout(1536);
  std::vector<uint8_t> nibbles(layout.nibble_bytes());
  std::vector<int8_t> residual(layout.residual_bytes());
  double width1 = 0, width2 = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<float> x = RandomVector(rng, 1536, 0);
    const std::vector<float> q = RandomVector(rng, 1536, 0);
    const CodeParams params = EncodeVector(layout, x, nibbles.data(), residual.data());
    const CodeQuery query(layout, q);
    int32_t dot = 0;
    const uint32_t row = 0;
    kernels::NibbleDotBatch()(nibbles.data(), layout.nibble_bytes(), &row, 1,
                              query.quantized.data(), layout.padded_dim, &dot);
    const Bounds b1 = Level1Bounds(query, params, dot);
    const Bounds b2 = Level2Bounds(query, params, nibbles.data(), residual.data());
    width1 += b1.hi - b1.lo;
    width2 += b2.hi - b2.lo;
  }
  // Level 1 brackets a unit gaussian's cosine within about +-0.14, level 2 within +-0.002.
  EXPECT_LT(width1 / 20, 0.4);
  EXPECT_LT(width2 * 20, width1);
}

TEST(CodeKernelsTest, Avx2MatchesPortable) {
  if (!kernels::HasAvx2()) GTEST_SKIP() << "no AVX2 on this CPU";
  std::mt19937 rng(3);
  for (uint32_t dim : {64u, 128u, 1536u}) {
    const CodeLayout layout(dim);
    constexpr size_t kRows = 9;
    std::vector<uint8_t> codes(kRows * layout.nibble_bytes());
    std::vector<int8_t> residual(layout.residual_bytes());
    std::vector<int8_t> query(dim);
    std::vector<float> fquery(dim);
    for (uint8_t& b : codes) b = static_cast<uint8_t>(rng());
    for (int8_t& r : residual) r = static_cast<int8_t>(static_cast<int>(rng() % 255) - 127);
    for (int8_t& q : query) q = static_cast<int8_t>(static_cast<int>(rng() % 255) - 127);
    std::normal_distribution<float> gauss;
    for (float& f : fquery) f = gauss(rng);
    const std::vector<uint32_t> rows = {8, 0, 3, 3, 1};
    std::vector<int32_t> portable(rows.size()), avx2(rows.size());
    kernels::NibbleDotBatchPortable(codes.data(), layout.nibble_bytes(), rows.data(), rows.size(),
                                    query.data(), dim, portable.data());
    kernels::NibbleDotBatchAvx2(codes.data(), layout.nibble_bytes(), rows.data(), rows.size(),
                                query.data(), dim, avx2.data());
    EXPECT_EQ(portable, avx2);
    const kernels::FloatDots p =
        kernels::FloatDotPortable(codes.data(), residual.data(), fquery.data(), dim);
    const kernels::FloatDots a =
        kernels::FloatDotAvx2(codes.data(), residual.data(), fquery.data(), dim);
    double abs_nibbles = 0, abs_residual = 0;
    for (uint32_t i = 0; i < dim; ++i) {
      abs_nibbles += 15.0 * std::abs(fquery[i]);
      abs_residual += 127.0 * std::abs(fquery[i]);
    }
    EXPECT_NEAR(p.nibbles, a.nibbles, kernels::FloatDotErrorFactor(dim) * abs_nibbles);
    EXPECT_NEAR(p.residual, a.residual, kernels::FloatDotErrorFactor(dim) * abs_residual);
  }
}

}  // namespace
}  // namespace ella::engine
