#pragma once
/// \file The geometric tolerances that depend on each other, named together with the reason
/// for each value: the traversal's tie tolerance and the contiguity it guarantees, the
/// integrator's contiguity test built on that guarantee, and the two allowances of a distributed
/// render (the hair around a rank's box, the rounding term of the core margin), which must both
/// exceed the rounding of float boxes. Kept in core so that accel, render and the margin rule
/// read the same numbers. (The inverse map's own tolerances live beside it, in
/// field/inverse_trilinear.h; see docs/model.md §5.)

namespace vrf {

/// Two ray parameters within kTieTolerance · (mesh extent + |t|) are one point for the traversal
/// (accel::CellGeometry::tieTolerance): face hits that close are a tie, resolved by a rule that
/// does not depend on the order Embree reports them in. 1e-10 is a few hundred double ulps at
/// the scale of the mesh: far above the rounding of one edge-function evaluation, far below any
/// real distance between two faces of float-coordinate cells (6e-8 relative).
inline constexpr double kTieTolerance = 1e-10;

/// The traversal's stated contiguity: consecutive intervals of a ray meet within this (relative
/// to a unit-sized mesh); tests/accel/cell_traversal_test.cpp holds every implementation to it.
/// It follows from the tie tolerance above: an exit and the next entry are the same face hit.
inline constexpr double kTraversalContiguity = 1e-9;

/// Two cell-interval ends closer than this, relative to the larger |t| (at least 1), are one
/// point, so consecutive cells form one stretch of the ray inside the mesh. The traversal
/// guarantees that the intervals cover the mesh with no gap and no overlap (accel/cell_traversal.h,
/// "Guarantees of every implementation"); its test (tests/accel/cell_traversal_test.cpp,
/// checkIntervals) holds every implementation to gaps and overlaps below 1e-9 on a unit-sized
/// mesh. 1e-7 leaves two orders of magnitude over that, and is still below what a real gap
/// between mesh parts can be: float node coordinates resolve only 6e-8 of their magnitude, so a
/// narrower gap is not defined by the mesh at all.
inline constexpr double kContiguityTolerance = 1e-7;

/// A rank's block box is grown by this fraction of the largest extent of the whole mesh before
/// the per-ray clip (VolumeRenderer's constructor): the clip is only a cull, and a sample the
/// block owns must never fall outside it through rounding of the slab test (the float box's
/// corners carry a relative error of 6e-8). Ownership itself is decided per sample by the
/// decomposition's rule, so a box that is too large costs a little work, never a double sample.
inline constexpr float kRegionBoxHair = 1e-5f;

/// The core margin of a distributed render is a little over one step (kMarginOverstep) plus
/// kCoreMarginRoundingAllowance times the largest extent of the mesh. The allowance plays the
/// role of the hair above for the cells a rank receives: block boxes and cell boxes are float, so
/// an overlap test near the margin can be off by ~6e-8 of the extent; 1e-5 is the same allowance
/// as the hair, so every sample that the grown clip box admits lies in a core cell.
inline constexpr double kCoreMarginRoundingAllowance = 1e-5;

/// Both margins of a distributed render are 1 % over the step and the largest cell diagonal they
/// must cover, so a ray one step past the block still finds its cell.
inline constexpr double kMarginOverstep = 1.01;

}  // namespace vrf
