#pragma once
/// \file Named point or cell arrays: scalars (1), vectors (3), tensors (9, row-major), or any
/// other component count a file holds.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/core/scalar_type.h"

namespace vrf::mesh {

/// One named array, stored as float32 whatever the file held (the renderer's precision).
struct DataArray {
  std::string name;
  int components = 1;
  std::vector<float> values;                   ///< tuples() * components values, tuple-major.
  ScalarType sourceType = ScalarType::Float32;  ///< What the file stored (reported by `vrf info`).

  std::size_t tuples() const {
    return components > 0 ? values.size() / static_cast<std::size_t>(components) : 0;
  }
  float at(std::size_t tuple, int component) const {
    return values[tuple * static_cast<std::size_t>(components) + static_cast<std::size_t>(component)];
  }
};

/// An ordered collection of arrays with unique names (point data or cell data).
class FieldSet {
 public:
  /// Adds an array; replaces an existing one of the same name.
  void add(DataArray array);
  const DataArray* find(std::string_view name) const;
  DataArray* find(std::string_view name);
  bool remove(std::string_view name);
  const std::vector<DataArray>& arrays() const { return arrays_; }
  std::vector<DataArray>& arrays() { return arrays_; }
  std::size_t size() const { return arrays_.size(); }
  bool empty() const { return arrays_.empty(); }

  /// The first array with `components` components, preferring one named in `preferred`.
  const DataArray* findVector(std::initializer_list<std::string_view> preferred, int components = 3) const;

 private:
  std::vector<DataArray> arrays_;
};

}  // namespace vrf::mesh
