#pragma once
/// \file The per-dataset pipeline: gradient -> orientation model -> optional clip (box, planes)
/// and threshold, producing a mesh with the per-node arrays the writer saves and the renderer
/// reads: velocity_gradient (9, row-major), vrf_normal (3), vrf_axis (3, zero where none),
/// vrf_case (0 iso, 1, 2, 3), vrf_weights (3: oriented, tumbling, iso), plus the selected derived
/// arrays (strain_rate, vorticity, q_criterion, speed).
///
/// The gradient and the orientation are computed on the whole input first, so clipping never
/// degrades the gradient at the cut (no artificial boundary nodes). A cell is kept when its
/// centroid is inside the box and on the kept side of every plane, and all of its nodes pass the
/// threshold; nodes no kept cell uses are dropped (survivors keep their relative order).

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "vrf/field/gradient.h"
#include "vrf/field/kinematics.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/orientation/orientation_model.h"

namespace vrf::orientation {

/// Axis-aligned clip box: cells whose centroid lies inside (bounds included) are kept.
struct ClipBox {
  Vec3d lower = Vec3d::Zero();
  Vec3d upper = Vec3d::Zero();
};

/// Clip plane: cells whose centroid c has (c - origin).normal >= 0 are kept.
struct ClipPlane {
  Vec3d origin = Vec3d::Zero();
  Vec3d normal = Vec3d::UnitZ();
};

/// Threshold on a point array: a cell is kept when every node's value lies in [lower, upper].
struct Threshold {
  std::string array;    ///< Any point array of the output (input arrays or derived ones).
  int component = -1;   ///< Component to test; -1 = magnitude (the value itself for 1 component).
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};

/// Everything the pipeline does.
struct DeriveOptions {
  field::GradientOptions gradient;       ///< Velocity array, or a given gradient array; source name.
  OrientationConfig orientation;         ///< Method, placement, solver, thresholds (scales are filled in).
  ScaleOverrides scales;                 ///< User-set reference scales.
  field::DerivedSelection derived;       ///< Extra kinematic arrays.
  std::optional<ClipBox> box;
  std::vector<ClipPlane> planes;
  std::optional<Threshold> threshold;
};

/// The pipeline's output mesh and what it found.
struct DeriveResult {
  mesh::HexMesh mesh;
  OrientationConfig config;               ///< Calibrated configuration that produced the arrays.
  ReferenceScales scales;
  std::array<std::uint64_t, 4> caseCounts{};  ///< Nodes per vrf_case (before clipping).
  std::uint64_t nodesWithoutValidCorner = 0;
  std::uint64_t cellsRemoved = 0;
};

/// Runs the pipeline on `input`. Throws InputError (naming options.gradient.source) for a missing
/// or malformed array, an empty box, a zero plane normal or a bad threshold.
DeriveResult deriveMesh(const mesh::HexMesh& input, const DeriveOptions& options);

/// Keeps only the cells with keep[c] != 0 and the nodes they use; copies every point and cell
/// array and the global node ids accordingly.
mesh::HexMesh extractCells(const mesh::HexMesh& input, const std::vector<std::uint8_t>& keep);

}  // namespace vrf::orientation
