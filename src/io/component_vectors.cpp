#include "vrf/io/component_vectors.h"

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace vrf::io {
namespace {

struct SuffixFamily {
  std::array<std::string_view, 3> suffixes;
};

constexpr std::array<SuffixFamily, 4> kFamilies{{
    {{"_x", "_y", "_z"}},
    {{"_X", "_Y", "_Z"}},
    {{"x", "y", "z"}},
    {{"X", "Y", "Z"}},
}};

bool endsWith(std::string_view text, std::string_view suffix) {
  return text.size() > suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

}  // namespace

std::vector<mesh::DataArray> assembleComponentVectors(std::vector<mesh::DataArray> arrays) {
  std::map<std::string, std::size_t, std::less<>> byName;
  for (std::size_t i = 0; i < arrays.size(); ++i)
    if (arrays[i].components == 1) byName.emplace(arrays[i].name, i);

  std::vector<bool> used(arrays.size(), false);
  // For each x component that starts a vector: the indices of its y and z components.
  std::map<std::size_t, std::array<std::size_t, 3>> vectorAt;
  std::vector<std::string> vectorNames(arrays.size());
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    if (used[i] || arrays[i].components != 1) continue;
    const std::string& name = arrays[i].name;
    for (const SuffixFamily& family : kFamilies) {
      if (!endsWith(name, family.suffixes[0])) continue;
      const std::string base = name.substr(0, name.size() - family.suffixes[0].size());
      const auto y = byName.find(base + std::string(family.suffixes[1]));
      const auto z = byName.find(base + std::string(family.suffixes[2]));
      if (y == byName.end() || z == byName.end() || used[y->second] || used[z->second]) continue;
      if (byName.count(base) != 0) continue;  // a scalar already has the vector's name
      if (arrays[y->second].values.size() != arrays[i].values.size() ||
          arrays[z->second].values.size() != arrays[i].values.size())
        continue;
      used[i] = used[y->second] = used[z->second] = true;
      vectorAt[i] = {i, y->second, z->second};
      vectorNames[i] = base;
      break;
    }
  }

  std::vector<mesh::DataArray> result;
  result.reserve(arrays.size());
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    const auto vector = vectorAt.find(i);
    if (vector != vectorAt.end()) {
      mesh::DataArray joined;
      joined.name = vectorNames[i];
      joined.components = 3;
      joined.sourceType = arrays[i].sourceType;
      const std::size_t tuples = arrays[i].values.size();
      joined.values.resize(tuples * 3);
      for (std::size_t c = 0; c < 3; ++c) {
        const std::vector<float>& component = arrays[vector->second[c]].values;
        for (std::size_t t = 0; t < tuples; ++t) joined.values[t * 3 + c] = component[t];
      }
      result.push_back(std::move(joined));
    } else if (!used[i]) {
      result.push_back(std::move(arrays[i]));
    }
  }
  return result;
}

}  // namespace vrf::io
