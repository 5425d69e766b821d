#pragma once
/// \file Which array of a mesh holds the velocity: the one rule of every command (`render`,
/// `derive`, `info`) and of the Python module.
///
/// 1. An explicit name (the scene's `input.velocity_array`, `derive --velocity`) wins: the point
///    array of that name, else the cell array of that name; it must have 3 components.
/// 2. Otherwise the names solvers write, compared case-insensitively, in the order of
///    kVelocityNames (`velocity`, `U`, `vel`, `V`: so `Velocity`, `VELOCITY`, OpenFOAM's `U` and
///    `u` all count), point data first, then cell data. The first name that matches decides;
///    two arrays of one association matching it (`U` and `u`) are ambiguous.
/// 3. Otherwise the only 3-component point array, else the only 3-component cell array.
/// Only 3-component arrays take part in 2 and 3. Ambiguity is an InputError listing the
/// candidates; finding nothing is one listing the arrays the mesh has.
///
/// Point data is preferred at every step because cell data must first be converted to point
/// data (field/cell_to_point.h), which smooths it.

#include <array>
#include <string>
#include <string_view>

#include "vrf/mesh/data_array.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::field {

/// The velocity names tried, compared case-insensitively, in this order (docs/scene.md).
inline constexpr std::array<std::string_view, 4> kVelocityNames{"velocity", "U", "vel", "V"};

/// Whether an array lives on the nodes or on the cells.
enum class Association { Point, Cell };

/// "point" or "cell": how `vrf info --json` and the messages name an association.
std::string_view associationName(Association association);

/// The array the rule chose.
struct VelocityArray {
  std::string name;
  Association association = Association::Point;
};

/// Applies the rule to the arrays of `pointData` and `cellData` (their names and component
/// counts; the values are not read, so a layout without values will do). `explicitName` empty
/// means "not given". `source` names the input in the InputError.
VelocityArray resolveVelocityArray(const mesh::FieldSet& pointData, const mesh::FieldSet& cellData,
                                   std::string_view explicitName, const std::string& source);

/// The same for the arrays of `mesh`; an explicit name that the reader skipped for its type
/// (mesh/skipped_array.h) is an InputError that says so.
VelocityArray resolveVelocityArray(const mesh::HexMesh& mesh, std::string_view explicitName, const std::string& source);

}  // namespace vrf::field
