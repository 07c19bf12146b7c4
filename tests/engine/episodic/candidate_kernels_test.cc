#include "episodic/candidate_kernels.h"

#include <gtest/gtest.h>

#include <bit>
#include <random>
#include <vector>

namespace ella::engine::candidate_kernels {
namespace {

/// Bit for bit: the exact search's pruning must not depend on the CPU.
void ExpectSameBits(const std::vector<double>& expected, const std::vector<double>& actual,
                    const char* what, kernels::KernelPath path) {
  ASSERT_EQ(expected.size(), actual.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(std::bit_cast<uint64_t>(expected[i]), std::bit_cast<uint64_t>(actual[i]))
        << what << "[" << i << "] on " << kernels::KernelPathName(path) << ": " << expected[i]
        << " vs " << actual[i];
  }
}

std::vector<double> Uniform(std::mt19937& rng, size_t n, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> v(n);
  for (double& x : v) x = u(rng);
  return v;
}

/// Candidate lists with tails after the vectors: all slots, and every third one.
std::vector<std::vector<uint32_t>> SlotLists(uint32_t slots) {
  std::vector<uint32_t> all(slots), some;
  for (uint32_t s = 0; s < slots; ++s) {
    all[s] = s;
    if (s % 3 == 1) some.push_back(s);
  }
  return {all, some};
}

TEST(CandidateKernelsTest, ProximityIsTheSameOnEveryPath) {
  std::mt19937 rng(5);
  constexpr uint32_t kSlots = 103;
  const std::vector<double> x = Uniform(rng, kSlots, -300, 300),
                            y = Uniform(rng, kSlots, -300, 300), z = Uniform(rng, kSlots, 0, 10);
  std::vector<uint8_t> flags(kSlots);
  for (uint8_t& f : flags) f = static_cast<uint8_t>(1 | (rng() % 4 == 0 ? 0 : 2));
  const LocationColumns columns{x.data(), y.data(), z.data(), flags.data(), 2};
  const Vec3 at{12.5, -40.25, 1.5};
  for (const std::vector<uint32_t>& slot : SlotLists(kSlots)) {
    const auto n = static_cast<uint32_t>(slot.size());
    std::vector<double> expected(n);
    const criteria::Extremes want =
        KernelsFor(kernels::KernelPath::kPortable)
            .proximity(columns, slot.data(), n, at, 1.0, expected.data());
    for (const kernels::KernelPath path : kernels::AvailablePaths()) {
      std::vector<double> out(n);
      const criteria::Extremes got =
          KernelsFor(path).proximity(columns, slot.data(), n, at, 1.0, out.data());
      ExpectSameBits(expected, out, "proximity", path);
      EXPECT_EQ(want.min, got.min);
      EXPECT_EQ(want.max, got.max);
    }
    // The portable path is the scalar formula, 0 without a location.
    for (uint32_t j = 0; j < n; ++j) {
      const uint32_t s = slot[j];
      EXPECT_EQ(expected[j],
                (flags[s] & 2) ? criteria::Proximity(at, Vec3{x[s], y[s], z[s]}, 1.0) : 0.0);
    }
  }
}

TEST(CandidateKernelsTest, RecencyBracketsHoldTheExactValueTightly) {
  std::mt19937 rng(9);
  constexpr uint32_t kSlots = 211;
  constexpr TimeMicros kNow = 40'000'000'000'000;
  constexpr double kDecay = 0.995;
  std::uniform_int_distribution<TimeMicros> hours_ago(0, 24 * kMicrosPerHour);
  std::vector<TimeMicros> accessed(kSlots);
  for (TimeMicros& t : accessed) t = kNow - hours_ago(rng);
  accessed[3] = kNow;              // just now: 1
  accessed[4] = kNow + 5'000'000;  // after the query: 1
  // Exponents of -703 (small but normal), -740 (subnormal), -745.5 (0 or the smallest
  // subnormal) and -800 (exactly 0).
  for (const auto& [slot, exponent] :
       {std::pair{5, 703.0}, std::pair{6, 740.0}, std::pair{7, 745.5}, std::pair{8, 800.0}}) {
    accessed[slot] = kNow - static_cast<TimeMicros>(exponent / kDecay * kMicrosPerHour);
  }
  for (const std::vector<uint32_t>& slot : SlotLists(kSlots)) {
    const auto n = static_cast<uint32_t>(slot.size());
    for (const kernels::KernelPath path : kernels::AvailablePaths()) {
      std::vector<double> lo(n), hi(n);
      KernelsFor(path).recency(accessed.data(), slot.data(), n, kNow, kDecay, lo.data(), hi.data());
      for (uint32_t j = 0; j < n; ++j) {
        const double exact = criteria::Recency(kNow, accessed[slot[j]], kDecay);
        EXPECT_LE(lo[j], exact) << kernels::KernelPathName(path) << " slot " << slot[j];
        EXPECT_GE(hi[j], exact) << kernels::KernelPathName(path) << " slot " << slot[j];
        if (exact == 0.0 && slot[j] == 8) {
          EXPECT_EQ(hi[j], 0.0) << "an underflowed recency is exact on every path";
        }
        // Tight enough to prune as exact values do (all but the tiny ones).
        if (exact > 1e-290) {
          EXPECT_LE(hi[j] - lo[j], 1e-11 * exact) << slot[j];
        }
      }
    }
  }
}

TEST(CandidateKernelsTest, LevelOneBoundsAreTheSameOnEveryPath) {
  std::mt19937 rng(6);
  const CodeLayout layout(96);
  constexpr uint32_t kRows = 45;
  std::normal_distribution<float> gauss;
  std::vector<int8_t> codes(kRows * layout.code_bytes());
  std::vector<CodeParams> params(kRows);
  for (uint32_t r = 0; r < kRows; ++r) {
    std::vector<float> v(layout.dim);
    // Row 7 is the zero vector: its bounds are exactly 0.
    if (r != 7) {
      for (float& f : v) f = gauss(rng);
    }
    params[r] = EncodeVector(layout, v, codes.data() + r * layout.code_bytes());
  }
  std::vector<float> q(layout.dim);
  for (float& f : q) f = gauss(rng);
  const CodeQuery query(layout, q);
  for (const std::vector<uint32_t>& owners : SlotLists(kRows)) {
    for (const bool scrambled : {false, true}) {
      // Rows in a row (read as blocks) and scrambled (gathered).
      const auto count = static_cast<uint32_t>(owners.size());
      std::vector<uint32_t> rows(count);
      for (uint32_t r = 0; r < count; ++r) rows[r] = scrambled ? (owners[r] * 7) % kRows : r;
      std::vector<int32_t> dots(count);
      kernels::Int8DotBatchPortable(codes.data(), layout.code_bytes(), rows.data(), count,
                                    query.quantized.data(), layout.padded_dim, dots.data());
      const std::vector<double> lo0 = Uniform(rng, kRows, -0.5, 0.0),
                                hi0 = Uniform(rng, kRows, 0, 1);
      std::vector<double> want_lo = lo0, want_hi = hi0;
      KernelsFor(kernels::KernelPath::kPortable)
          .add_level1(query, params.data(), rows.data(), dots.data(), owners.data(), count,
                      want_lo.data(), want_hi.data());
      for (uint32_t r = 0; r < count; ++r) {
        const Bounds b = Level1Bounds(query, params[rows[r]], dots[r]);
        EXPECT_EQ(want_lo[owners[r]], lo0[owners[r]] + b.lo);
        EXPECT_LE(b.lo, b.hi);
      }
      for (const kernels::KernelPath path : kernels::AvailablePaths()) {
        std::vector<double> lo = lo0, hi = hi0;
        KernelsFor(path).add_level1(query, params.data(), rows.data(), dots.data(), owners.data(),
                                    count, lo.data(), hi.data());
        ExpectSameBits(want_lo, lo, "lo", path);
        ExpectSameBits(want_hi, hi, "hi", path);
      }
    }
  }
}

TEST(CandidateKernelsTest, ScoreBoundsAreTheSameOnEveryPath) {
  std::mt19937 rng(7);
  constexpr uint32_t kN = 61;
  const std::vector<double> recency_lo = Uniform(rng, kN, 0, 0.9),
                            proximity = Uniform(rng, kN, 0, 2);
  std::vector<double> recency_hi = recency_lo;
  for (double& r : recency_hi) r += 1e-6;
  // Relevance brackets normalise to below 0 and above 1 too: the clamp is exercised.
  const std::vector<double> lo = Uniform(rng, kN, -0.6, 0.5), width = Uniform(rng, kN, 0, 0.8);
  std::vector<double> hi(kN);
  for (uint32_t j = 0; j < kN; ++j) hi[j] = lo[j] + width[j];
  for (const bool proximity_used : {false, true}) {
    for (const bool relevance_used : {false, true}) {
      ScoreBoundTerms terms;
      terms.recency = {0.7, 0.0, -0.1, 1.25};
      terms.proximity = {1.3, 0.0, -0.2, 0.6};
      terms.relevance = {1.1, 0.0, -0.05, 1.1};
      terms.proximity_used = proximity_used;
      terms.relevance_used = relevance_used;
      terms.weight_sum = 0.7 + (proximity_used ? 1.3 : 0) + (relevance_used ? 1.1 : 0);
      terms.slack = 1e-12;
      std::vector<double> want_lo(kN), want_hi(kN);
      KernelsFor(kernels::KernelPath::kPortable)
          .score_bounds(terms, recency_lo.data(), recency_hi.data(), proximity.data(), lo.data(),
                        hi.data(), kN, want_lo.data(), want_hi.data());
      for (uint32_t j = 0; j < kN; ++j) EXPECT_LT(want_lo[j], want_hi[j]);
      for (const kernels::KernelPath path : kernels::AvailablePaths()) {
        std::vector<double> got_lo(kN), got_hi(kN);
        KernelsFor(path).score_bounds(terms, recency_lo.data(), recency_hi.data(), proximity.data(),
                                      lo.data(), hi.data(), kN, got_lo.data(), got_hi.data());
        ExpectSameBits(want_lo, got_lo, "score_lo", path);
        ExpectSameBits(want_hi, got_hi, "score_hi", path);
      }
    }
  }
}

TEST(CandidateKernelsTest, SelectionsAgreeWithTheirDefinition) {
  std::mt19937 rng(8);
  constexpr uint32_t kN = 77;
  std::vector<double> values = Uniform(rng, kN, 0, 1);
  values[40] = 0.5;  // equal to the bound: selected both ways
  for (const kernels::KernelPath path : kernels::AvailablePaths()) {
    const Kernels& k = KernelsFor(path);
    for (const bool at_least : {true, false}) {
      std::vector<uint32_t> out(kN), want;
      for (uint32_t j = 0; j < kN; ++j) {
        if (at_least ? values[j] >= 0.5 : values[j] <= 0.5) want.push_back(j);
      }
      out.resize(k.select(values.data(), kN, 0.5, at_least, out.data()));
      EXPECT_EQ(out, want) << kernels::KernelPathName(path) << " at_least " << at_least;
    }
    const criteria::Extremes range = k.extremes(values.data(), kN);
    EXPECT_EQ(range.min, *std::min_element(values.begin(), values.end()));
    EXPECT_EQ(range.max, *std::max_element(values.begin(), values.end()));
    for (const uint32_t begin : {0u, 5u, 76u}) {
      for (const double bound : {0.9, 0.99, 2.0}) {
        uint32_t want = kN;
        for (uint32_t j = begin; j < kN && want == kN; ++j) {
          if (values[j] > bound) want = j;
        }
        EXPECT_EQ(k.find_above(values.data(), begin, kN, bound), want)
            << kernels::KernelPathName(path) << " from " << begin << " above " << bound;
      }
    }
  }
}

}  // namespace
}  // namespace ella::engine::candidate_kernels
