#pragma once
/// \file The integrator's geometric tolerances, named together with the reason for each value.
/// (The inverse map's own tolerances live beside it, in field/inverse_trilinear.h.)

namespace vrf::render {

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

}  // namespace vrf::render
