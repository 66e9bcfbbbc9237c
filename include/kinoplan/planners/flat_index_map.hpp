#pragma once
/// \file flat_index_map.hpp
/// A hash map from 64-bit lattice keys to vertex ids, for the searches on lattices and cells
/// (lattice.hpp, cell.hpp, primitive_lattice.hpp): the book's alternative to an exponential array
/// (Section 14.4.2).

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace kinoplan::planners::detail {

/// Lattice key -> vertex id: open addressing with linear probing (no allocation per vertex;
/// the table doubles at half load).
class FlatIndexMap {
public:
  static constexpr std::uint64_t empty_key = ~std::uint64_t{0};
  void clear() {
    keys_.assign(1024, empty_key);
    values_.assign(1024, -1);
    size_ = 0;
  }
  /// The id stored for k, or -1.
  int find(std::uint64_t k) const {
    if (keys_.empty()) return -1;
    for (std::size_t i = slot(k);; i = (i + 1) & (keys_.size() - 1)) {
      if (keys_[i] == k) return values_[i];
      if (keys_[i] == empty_key) return -1;
    }
  }
  /// Stores id for k (k not present yet).
  void insert(std::uint64_t k, int id) {
    if (keys_.empty()) clear();
    if (2 * (size_ + 1) > keys_.size()) grow();
    place(k, id);
    ++size_;
  }

  /// Stores id for k, replacing the id stored for k if there is one.
  void assign(std::uint64_t k, int id) {
    if (!keys_.empty())
      for (std::size_t i = slot(k);; i = (i + 1) & (keys_.size() - 1)) {
        if (keys_[i] == k) {
          values_[i] = id;
          return;
        }
        if (keys_[i] == empty_key) break;
      }
    insert(k, id);
  }

private:
  std::size_t slot(std::uint64_t k) const {
    k ^= k >> 33;  // the finaliser of MurmurHash3: neighbouring lattice keys spread out
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return static_cast<std::size_t>(k) & (keys_.size() - 1);
  }
  void place(std::uint64_t k, int id) {
    std::size_t i = slot(k);
    while (keys_[i] != empty_key) i = (i + 1) & (keys_.size() - 1);
    keys_[i] = k;
    values_[i] = id;
  }
  void grow() {
    std::vector<std::uint64_t> keys = std::move(keys_);
    std::vector<int> values = std::move(values_);
    keys_.assign(2 * keys.size(), empty_key);
    values_.assign(2 * keys.size(), -1);
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (keys[i] != empty_key) place(keys[i], values[i]);
  }
  std::vector<std::uint64_t> keys_;
  std::vector<int> values_;
  std::size_t size_ = 0;
};

}  // namespace kinoplan::planners::detail
