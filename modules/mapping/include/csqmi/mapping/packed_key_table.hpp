#pragma once
/// @file The one open-addressing hash table of csqmi's modules, keyed by packed 64-bit keys
/// (mapping::packKey of a cell, mapping::packBlockKey of a block; any key but ~0).
///
/// Linear probing in a power-of-two table at load <= 1/2 with Fibonacci hashing (the key times
/// 2^64 / golden ratio, top bits), backward-shift deletion (no tombstones). The block table of
/// OccupancyMap and the AnyHit map of the information module share it; it is public so that
/// csqmi's other modules can use it too, but it is a helper (namespace detail), not part of the
/// mapping API proper.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace csqmi::mapping::detail {

/// Slot of a packed key in a table of 2^(64 - shift) slots.
[[nodiscard]] constexpr size_t packedKeySlot(uint64_t key, unsigned shift) {
  return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> shift);
}

/// Hash map from a packed key to a trivially copyable `Value`.
template <class Value>
class PackedKeyTable {
 public:
  static constexpr uint64_t kEmptyKey = ~uint64_t{0};

  PackedKeyTable() { reset(16); }
  /// Empties the table with room for about `expected` keys before it grows. O(capacity).
  void reset(size_t expected) {
    size_t cap = 16;
    while (cap < 2 * expected) cap <<= 1;
    slots_.assign(cap, Slot{});
    shift_ = 64;
    for (size_t c = cap; c > 1; c >>= 1) --shift_;
    mask_ = cap - 1;
    size_ = 0;
  }
  [[nodiscard]] size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] size_t capacity() const { return slots_.size(); }
  [[nodiscard]] size_t memoryBytes() const { return slots_.capacity() * sizeof(Slot); }

  /// The value of `key`, nullptr when absent.
  [[nodiscard]] Value* find(uint64_t key) {
    size_t i = packedKeySlot(key, shift_);
    while (true) {
      Slot& s = slots_[i];
      if (s.key == key) return &s.value;
      if (s.key == kEmptyKey) return nullptr;
      i = (i + 1) & mask_;
    }
  }
  [[nodiscard]] const Value* find(uint64_t key) const {
    return const_cast<PackedKeyTable*>(this)->find(key);
  }
  /// Inserts key -> value unless the key is present; returns the stored value and whether it
  /// was inserted (an existing value is left untouched). Pointers to values end at the next
  /// insertion or erase.
  std::pair<Value*, bool> insert(uint64_t key, const Value& value) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    size_t i = packedKeySlot(key, shift_);
    while (true) {
      Slot& s = slots_[i];
      if (s.key == key) return {&s.value, false};
      if (s.key == kEmptyKey) {
        s.key = key;
        s.value = value;
        ++size_;
        return {&s.value, true};
      }
      i = (i + 1) & mask_;
    }
  }
  /// Removes `key`; false when absent.
  bool erase(uint64_t key) {
    size_t i = packedKeySlot(key, shift_);
    while (slots_[i].key != key) {
      if (slots_[i].key == kEmptyKey) return false;
      i = (i + 1) & mask_;
    }
    // Backward shift: pull later entries of the probe run into the hole unless their home slot
    // lies cyclically in (hole, j].
    size_t j = i;
    while (true) {
      j = (j + 1) & mask_;
      if (slots_[j].key == kEmptyKey) break;
      const size_t h = packedKeySlot(slots_[j].key, shift_);
      const bool stays = (i <= j) ? (i < h && h <= j) : (i < h || h <= j);
      if (!stays) {
        slots_[i] = slots_[j];
        i = j;
      }
    }
    slots_[i] = Slot{};
    --size_;
    return true;
  }
  /// Calls f(uint64_t key, Value& value) for every entry, in slot order.
  template <class F>
  void forEach(F&& f) {
    for (Slot& s : slots_)
      if (s.key != kEmptyKey) f(s.key, s.value);
  }
  template <class F>
  void forEach(F&& f) const {
    for (const Slot& s : slots_)
      if (s.key != kEmptyKey) f(s.key, static_cast<const Value&>(s.value));
  }

 private:
  struct Slot {
    uint64_t key = kEmptyKey;
    Value value{};
  };
  void grow() {
    std::vector<Slot> old;
    old.swap(slots_);
    slots_.assign(old.size() * 2, Slot{});
    mask_ = slots_.size() - 1;
    --shift_;
    for (const Slot& s : old) {
      if (s.key == kEmptyKey) continue;
      size_t i = packedKeySlot(s.key, shift_);
      while (slots_[i].key != kEmptyKey) i = (i + 1) & mask_;
      slots_[i] = s;
    }
  }
  std::vector<Slot> slots_;
  size_t mask_ = 0;
  unsigned shift_ = 64;
  size_t size_ = 0;
};

}  // namespace csqmi::mapping::detail
