#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace ella {

/// Numbers distinct 64-bit keys in the order they are first inserted: an open-addressing table
/// of flat arrays, for per-frame voxel sets of a few thousand keys (std::unordered_set allocates
/// a node per key, and that allocation was the cost of voxel bookkeeping).
class FlatKeyIndex {
 public:
  explicit FlatKeyIndex(size_t expected = 0) { Reset(expected); }

  /// Empties the index and sizes it for `expected` keys without growing.
  void Reset(size_t expected) {
    size_t capacity = 16;
    while (capacity < 2 * expected) capacity *= 2;
    slots_.assign(capacity, 0);
    keys_.clear();
    keys_.reserve(expected);
  }

  /// The key's number, and whether it was new.
  std::pair<uint32_t, bool> Insert(uint64_t key) {
    if (2 * (keys_.size() + 1) > slots_.size()) Grow();  // at most half full: short probes
    size_t slot = SlotOf(key);
    for (; slots_[slot] != 0; slot = (slot + 1) & (slots_.size() - 1)) {
      if (keys_[slots_[slot] - 1] == key) return {slots_[slot] - 1, false};
    }
    keys_.push_back(key);
    slots_[slot] = static_cast<uint32_t>(keys_.size());
    return {slots_[slot] - 1, true};
  }

  /// The key's number, or nullopt when it was never inserted.
  std::optional<uint32_t> Find(uint64_t key) const {
    for (size_t slot = SlotOf(key); slots_[slot] != 0; slot = (slot + 1) & (slots_.size() - 1)) {
      if (keys_[slots_[slot] - 1] == key) return slots_[slot] - 1;
    }
    return std::nullopt;
  }

  bool Contains(uint64_t key) const { return Find(key).has_value(); }

  size_t size() const { return keys_.size(); }
  /// The keys by number.
  const std::vector<uint64_t>& keys() const { return keys_; }

 private:
  size_t SlotOf(uint64_t key) const {
    return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> 17) & (slots_.size() - 1);
  }

  void Grow() {
    slots_.assign(slots_.size() * 2, 0);
    for (size_t i = 0; i < keys_.size(); ++i) {
      size_t slot = SlotOf(keys_[i]);
      while (slots_[slot] != 0) slot = (slot + 1) & (slots_.size() - 1);
      slots_[slot] = static_cast<uint32_t>(i + 1);
    }
  }

  std::vector<uint32_t> slots_;  ///< 0: empty; else the key's number + 1
  std::vector<uint64_t> keys_;   ///< by number
};

}  // namespace ella
