#include "ella/engine/core/text_embedder.h"

#include <cctype>
#include <cmath>
#include <string>

namespace ella::engine {
namespace {

constexpr float kWordWeight = 1.0f;
constexpr float kTrigramWeight = 0.5f;

/// FNV-1a followed by a splitmix64 finaliser: stable across platforms, well mixed in all bits.
uint64_t StableHash(absl::string_view bytes, uint64_t seed) {
  uint64_t h = 14695981039346656037ull ^ seed;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  h += 0x9e3779b97f4a7c15ull;
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
  return h ^ (h >> 31);
}

/// ASCII letters and digits, plus every byte of a multi-byte UTF-8 sequence, so that words in
/// other scripts stay whole.
bool IsWordByte(unsigned char c) { return std::isalnum(c) != 0 || c >= 0x80; }

void AddFeature(absl::string_view feature, uint64_t seed, float weight, std::vector<float>& out) {
  const uint64_t h = StableHash(feature, seed);
  const size_t bucket = static_cast<size_t>(h % out.size());
  out[bucket] += (h >> 63) != 0 ? weight : -weight;
}

}  // namespace

HashedTextEmbedder::HashedTextEmbedder(uint32_t dim) : dim_(dim) {}

std::vector<float> HashedTextEmbedder::Embed(absl::string_view text) const {
  std::vector<float> out(dim_, 0.0f);
  bool any = false;
  std::string word;
  for (size_t i = 0; i <= text.size(); ++i) {
    const unsigned char c = i < text.size() ? static_cast<unsigned char>(text[i]) : ' ';
    if (IsWordByte(c)) {
      word.push_back(static_cast<char>(std::tolower(c)));
      continue;
    }
    if (word.empty()) continue;
    any = true;
    AddFeature(word, /*seed=*/1, kWordWeight, out);
    const std::string padded = "^" + word + "$";
    for (size_t j = 0; j + 3 <= padded.size(); ++j) {
      AddFeature(absl::string_view(padded).substr(j, 3), /*seed=*/2, kTrigramWeight, out);
    }
    word.clear();
  }
  double norm = 0.0;
  for (float v : out) norm += static_cast<double>(v) * v;
  if (!any || norm == 0.0) return {};
  const float inv = static_cast<float>(1.0 / std::sqrt(norm));
  for (float& v : out) v *= inv;
  return out;
}

}  // namespace ella::engine
