#pragma once

// <immintrin.h> for the files with AVX-512 kernels. GCC 12 flags the intrinsics' own undefined
// pass-through operands (_mm512_undefined_pd and the like) as uninitialised once they are
// inlined into a target("avx512f") function; the warnings point into the header, so they are
// silenced for it. That only works where this is the first include of <immintrin.h>, so the
// files that use it are kept out of unity batches (memory_engine/CMakeLists.txt).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#else
#include <immintrin.h>
#endif
