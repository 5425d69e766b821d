#pragma once
/// \file The point data a frame samples, prepared once per dataset (or per timestep): the
/// velocity gradient and calibrated orientation model of the flake models, or the scalar of
/// scalar mode, plus the whole mesh's bounds and default step.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "vrf/core/types.h"
#include "vrf/mesh/data_array.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/orientation/orientation_model.h"
#include "vrf/orientation/orientation_state.h"
#include "vrf/parallel/communicator.h"
#include "vrf/render/scene.h"

namespace vrf::render {

/// Point data a frame samples, prepared once per dataset (or per timestep).
struct PreparedField {
  const mesh::HexMesh* mesh = nullptr;
  mesh::DataArray gradient;                      ///< J per node, 9 components (flake models).
  const mesh::DataArray* velocity = nullptr;     ///< u per node (flake models).
  orientation::OrientationConfig orientation;    ///< Calibrated against the data.
  orientation::NodeStates nodeStates;            ///< Per-node states (placement Node only).
  std::vector<float> scalar;                     ///< Per-node value (scalar mode only).
  double scalarMin = 0.0, scalarMax = 0.0;       ///< Finite range of `scalar`.
  std::string scalarName;
  Bounds3f bounds;           ///< Bounds of the whole mesh (all ranks together).
  double defaultStep = 1.0;  ///< mesh::CellStatistics::defaultStep() of the whole mesh.
};

/// What a rank of a distributed run knows beyond its own part of the mesh: which of its nodes
/// carry exact (serial) gradients, and the whole mesh's bounds and default step. The calibration
/// scales and the scalar range are reduced over `communicator` from the trusted nodes only, so
/// every rank gets the one-process values.
struct DistributedFieldContext {
  parallel::Communicator* communicator = nullptr;
  std::span<const std::uint8_t> trustedNodes;  ///< 1 per node of the local mesh whose data is exact.
  Bounds3f bounds;
  double defaultStep = 1.0;
};

/// What a prepared cache holds of prepareField's work on its data, exactly as prepareField
/// computes it from the same data (render/prepared_cache.h): taken over instead of computed again.
struct StoredFieldPreparation {
  /// The nodal J (9 components): taken over rather than copied out of the mesh, since a copy
  /// of 36 bytes per node is gigabytes of fresh pages to fault in.
  std::optional<mesh::DataArray> gradient;
  std::optional<Bounds3f> bounds;                      ///< mesh.bounds().
  std::optional<double> defaultStep;                   ///< measureCells(mesh).defaultStep().
  std::optional<orientation::ReferenceScales> scales;  ///< measureScales(gradient, velocity); with `gradient` only.
};

/// Computes the gradient, calibrates the orientation model and extracts the scalar of the scene's
/// model. `source` names the data in errors (missing arrays). With a context, the mesh is one
/// rank's part and the data-dependent scales are global reductions. What `stored` holds (one
/// process only) is taken instead of computed.
PreparedField prepareField(const mesh::HexMesh& mesh, const SceneDesc& scene, const std::string& source,
                           const DistributedFieldContext* context = nullptr, StoredFieldPreparation stored = {});

}  // namespace vrf::render
