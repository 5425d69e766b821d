#pragma once
/// \file The face walk's per-cell exit test: the exiting hits of intersectCell<true>, bit for
/// bit, from a float sign mask (exit_kernel.h) instead of 12 double triangle tests.
///
/// Per cell: local node 0 is sheared in double, the kernel evaluates the 24 edge functions in
/// float around it with an error bound; edges it cannot decide are evaluated by the double path
/// (edgeFunction), so every sign is the double path's exact one and the two cells of a shared
/// face see the same signs. Only the exits found get t, computed as intersectSortedTriangle does
/// on the key-ordered vertices, so the hits equal intersectCell<true>'s in value and order. A
/// cell whose double edge function is zero or NaN somewhere (coincident or non-finite nodes)
/// goes to intersectCell<true> itself.
///
/// The kernel is chosen once: AVX2 where the CPU has it, else the portable one; the environment
/// variable VRF_EXIT_KERNEL=portable (or ExitKernel::Portable) forces the portable one, and
/// VRF_EXIT_KERNEL=triangles (ExitKernel::TriangleTests) the triangle tests the kernels replace.

#include "vrf/accel/exit_kernel.h"
#include "vrf/accel/hex_intersect.h"

namespace vrf::accel {

/// Which implementation of the exit kernel to use.
enum class ExitKernel {
  Auto,      ///< AVX2 if the CPU supports it and VRF_EXIT_KERNEL is not "portable".
  Portable,  ///< The portable C++ kernel.
  Avx2,      ///< AVX2 (falls back to Portable where the CPU or the build lacks it).
  TriangleTests,  ///< No kernel: intersectCell<true>'s 12 double triangle tests (the reference).
};

/// A ray prepared for the exit test of one traversal (its float frame for the kernel).
struct ExitRay {
  const ShearedRay* sheared;
  exit_kernel::RayFrame frame;

  /// Prepares `sheared` (which must outlive this) for cells of `geometry`.
  ExitRay(const ShearedRay& sheared, const CellGeometry& geometry);
};

/// The exit test of one mesh.
class CellExitTest {
 public:
  explicit CellExitTest(const CellGeometry& geometry, ExitKernel kernel = ExitKernel::Auto);

  /// The exiting hits of `cell`, as intersectCell<true>(geometry, cell, *ray.sheared, hits).
  int exits(mesh::CellId cell, const ExitRay& ray, FaceHit* hits) const;

  /// The kernel in use (Portable, Avx2 or TriangleTests).
  ExitKernel kernel() const { return kernel_; }
  /// Whether this build and CPU can run the AVX2 kernel.
  static bool avx2Available();

 private:
  using Kernel = exit_kernel::CellSigns (*)(const float*, const std::uint32_t*, const exit_kernel::RayFrame&, float,
                                            float, unsigned);
  const CellGeometry* geometry_;
  const float* points_;
  ExitKernel kernel_;
  Kernel signs_;
};

}  // namespace vrf::accel
