#pragma once

#include <cstdint>
#include <vector>

#include "absl/strings/string_view.h"

namespace ella::engine {

/// Name of the built-in text embedder recorded in an agent's embedding spec.
inline constexpr char kBuiltinTextModel[] = "ella-hash-text-v1";
/// Default dimension of the built-in text embedder (any dimension from 16 up works).
inline constexpr uint32_t kDefaultTextDim = 384;
inline constexpr uint32_t kMinBuiltinTextDim = 16;

/// Offline text embedding with no model file: feature hashing of lower-cased words (weight 1) and
/// of their character trigrams (weight 0.5, so spelling variants and inflections overlap), each
/// hashed to a bucket and a sign, then L2-normalised. Deterministic across machines and runs.
class HashedTextEmbedder {
 public:
  explicit HashedTextEmbedder(uint32_t dim);

  uint32_t dim() const { return dim_; }

  /// The unit-length embedding of `text`, or an empty vector when it has no word characters.
  std::vector<float> Embed(absl::string_view text) const;

 private:
  uint32_t dim_;
};

}  // namespace ella::engine
