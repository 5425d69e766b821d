#pragma once
/// \file How far beyond its k-d block a rank of a distributed render needs the mesh — a fact of
/// the ray caster, given to the distributed load as numbers (distributed::DomainMargins):
/// - core = the block grown by the sampling margin (a little over one step). Every point of a ray
///   within a step of the block lies in a core cell, so the rank sees the mesh's true coverage
///   there and gives each of its samples the same segment as one process does;
/// - ghost = core + the largest cell diagonal (a little over), which includes every cell sharing
///   a node with a core cell, so the corner-weighted nodal gradient at every node of a core cell
///   equals the one-process gradient (the "trusted" nodes);
/// - when the scene differentiates a field that is converted from cell data (render/
///   scene_arrays.h), a node's value needs all cells around it, and its gradient the values at
///   the neighbouring nodes: the ghost margin then covers a second largest cell diagonal, and the
///   scene's cell arrays travel with the cells.

#include "vrf/core/types.h"
#include "vrf/distributed/domain_loading.h"
#include "vrf/render/scene.h"

namespace vrf::render {

/// The margins for sampling step `step` (> 0) on a mesh whose largest cell diagonal is
/// `maxCellDiagonal` and whose bounds are `meshBounds` (whose extent sets a rounding allowance).
/// `cellRings` (1 or 2) is how many rings of cells around a core cell's nodes the ghost margin holds.
distributed::DomainMargins renderMargins(double step, double maxCellDiagonal, const Bounds3f& meshBounds,
                                         int cellRings = 1);

/// The rule for a scene's sampling.step: `sceneStep` when > 0, else the mesh's default step.
distributed::MarginRule renderMarginRule(double sceneStep);

/// The rule for `scene`: its sampling step as above; the cell arrays the scene samples travel
/// with the cells, and a differentiated one adds the second ring. When the arrays cannot be
/// found, the rule asks for none: preparing the field reports that, once for all ranks.
distributed::MarginRule renderMarginRule(const SceneDesc& scene);

}  // namespace vrf::render
