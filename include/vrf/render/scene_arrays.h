#pragma once
/// \file The arrays a scene samples from a mesh, and where they live: the velocity of the flake
/// models (and of scalar mode's default, the speed), chosen by field/velocity_array.h's rule, or
/// scalar mode's `transfer_function.array`. Either may be cell data only (finite-volume solvers
/// write cell values); such an array is converted to point data after loading
/// (field/cell_to_point.h) with a note on stderr, in one process and on every rank alike.

#include <string>
#include <vector>

#include "vrf/field/velocity_array.h"
#include "vrf/mesh/data_array.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/render/scene.h"

namespace vrf::render {

/// One array a scene samples.
struct SceneArray {
  std::string name;
  field::Association association = field::Association::Point;
  /// vrf computes the gradient of it (the velocity of the flake models without
  /// input.gradient_array): a node's gradient then reads the array at the neighbouring nodes.
  bool differentiated = false;
};

/// The arrays `scene` samples from a mesh with these point and cell arrays (names and
/// components are enough). InputError (naming `source`) when the velocity cannot be chosen or
/// scalar mode's array is neither point nor cell data.
std::vector<SceneArray> sceneArrays(const mesh::FieldSet& pointData, const mesh::FieldSet& cellData,
                                    const SceneDesc& scene, const std::string& source);

/// Adds to `mesh` the point-data conversion of every array the scene samples that the mesh holds
/// as cell data only; returns the notes to print, one per converted array.
std::vector<std::string> convertSceneCellData(mesh::HexMesh& mesh, const SceneDesc& scene, const std::string& source);

}  // namespace vrf::render
