#pragma once

// Which instruction set the engine's int8 code kernels use on this machine, for logs and
// benchmark reports.
namespace ella::engine {

/// "portable", "avx2", "avx-vnni" or "avx512-vnni": the strongest the CPU has, or the one
/// ELLA_SIMD names (ELLA_DISABLE_SIMD=1: portable).
const char* ActiveKernelPathName();

}  // namespace ella::engine
