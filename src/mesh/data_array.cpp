#include "vrf/mesh/data_array.h"

#include <algorithm>

namespace vrf::mesh {

void FieldSet::add(DataArray array) {
  if (DataArray* existing = find(array.name)) {
    *existing = std::move(array);
    return;
  }
  arrays_.push_back(std::move(array));
}

const DataArray* FieldSet::find(std::string_view name) const {
  auto it = std::find_if(arrays_.begin(), arrays_.end(), [&](const DataArray& a) { return a.name == name; });
  return it == arrays_.end() ? nullptr : &*it;
}

DataArray* FieldSet::find(std::string_view name) {
  return const_cast<DataArray*>(static_cast<const FieldSet*>(this)->find(name));
}

bool FieldSet::remove(std::string_view name) {
  auto it = std::find_if(arrays_.begin(), arrays_.end(), [&](const DataArray& a) { return a.name == name; });
  if (it == arrays_.end()) return false;
  arrays_.erase(it);
  return true;
}

const DataArray* FieldSet::findVector(std::initializer_list<std::string_view> preferred, int components) const {
  for (std::string_view name : preferred)
    if (const DataArray* a = find(name); a != nullptr && a->components == components) return a;
  for (const DataArray& a : arrays_)
    if (a.components == components) return &a;
  return nullptr;
}

}  // namespace vrf::mesh
