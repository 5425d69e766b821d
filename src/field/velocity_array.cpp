#include "vrf/field/velocity_array.h"

#include <cctype>
#include <vector>

#include "vrf/core/error.h"

namespace vrf::field {
namespace {

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

/// "1 component", "9 components".
std::string components(int count) { return std::to_string(count) + (count == 1 ? " component" : " components"); }

struct Candidate {
  const mesh::DataArray* array;
  Association association;
};

std::string describe(const Candidate& c) {
  return std::string(associationName(c.association)) + " array '" + c.array->name + "'";
}

/// "point array 'U', cell array 'U'".
std::string list(const std::vector<Candidate>& candidates) {
  std::string text;
  for (const Candidate& c : candidates) text += (text.empty() ? "" : ", ") + describe(c);
  return text;
}

/// Every array of both sets with its component count, for the "nothing found" message.
std::string inventory(const mesh::FieldSet& pointData, const mesh::FieldSet& cellData) {
  std::string text;
  for (const auto& [set, association] : {std::pair{&pointData, Association::Point}, std::pair{&cellData, Association::Cell}})
    for (const mesh::DataArray& a : set->arrays())
      text += (text.empty() ? "" : ", ") + std::string(associationName(association)) + " '" + a.name + "' (" +
              components(a.components) + ")";
  return text.empty() ? "the mesh has no point or cell arrays" : "the mesh has " + text;
}

VelocityArray chosen(const Candidate& c) { return {c.array->name, c.association}; }

}  // namespace

std::string_view associationName(Association association) {
  return association == Association::Point ? "point" : "cell";
}

VelocityArray resolveVelocityArray(const mesh::FieldSet& pointData, const mesh::FieldSet& cellData,
                                   std::string_view explicitName, const std::string& source) {
  const std::pair<const mesh::FieldSet*, Association> sets[] = {{&pointData, Association::Point},
                                                                {&cellData, Association::Cell}};
  if (!explicitName.empty()) {
    for (const auto& [set, association] : sets)
      if (const mesh::DataArray* a = set->find(explicitName)) {
        if (a->components != 3)
          throwInputError(source, "velocity array",
                          std::string(associationName(association)) + " array '" + a->name + "' has " +
                              components(a->components) + "; the velocity needs 3");
        return {a->name, association};
      }
    throwInputError(source, "velocity array",
                    "no point or cell array named '" + std::string(explicitName) + "'; " + inventory(pointData, cellData));
  }
  // The solvers' names, point data before cell data.
  for (const auto& [set, association] : sets)
    for (const std::string_view name : kVelocityNames) {
      std::vector<Candidate> matches;
      for (const mesh::DataArray& a : set->arrays())
        if (a.components == 3 && equalsIgnoreCase(a.name, name)) matches.push_back({&a, association});
      if (matches.size() == 1) return chosen(matches.front());
      if (matches.size() > 1)
        throwInputError(source, "velocity array",
                        "ambiguous: " + list(matches) + " all match the name '" + std::string(name) +
                            "'; choose one with input.velocity_array (derive: --velocity)");
    }
  // The only 3-component array.
  for (const auto& [set, association] : sets) {
    std::vector<Candidate> vectors;
    for (const mesh::DataArray& a : set->arrays())
      if (a.components == 3) vectors.push_back({&a, association});
    if (vectors.size() == 1) return chosen(vectors.front());
    if (vectors.size() > 1)
      throwInputError(source, "velocity array",
                      "ambiguous: none is named velocity, U, vel or V, and there are " + std::to_string(vectors.size()) +
                          " 3-component " + std::string(associationName(association)) + " arrays (" + list(vectors) +
                          "); choose one with input.velocity_array (derive: --velocity)");
  }
  throwInputError(source, "velocity array",
                  "no 3-component point or cell array to use as the velocity; " + inventory(pointData, cellData));
}

VelocityArray resolveVelocityArray(const mesh::HexMesh& mesh, std::string_view explicitName, const std::string& source) {
  if (!explicitName.empty() && !mesh.pointData.find(explicitName) && !mesh.cellData.find(explicitName))
    for (const mesh::SkippedArray& skipped : mesh.skippedArrays)
      if (skipped.name == explicitName)
        throwInputError(source, "velocity array", "the " + skipped.describe() + " was skipped: vrf reads numeric arrays only");
  return resolveVelocityArray(mesh.pointData, mesh.cellData, explicitName, source);
}

}  // namespace vrf::field
