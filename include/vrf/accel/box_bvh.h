#pragma once
/// \file A BVH over user boxes, queried along a ray: the only door to Embree (the .cpp is the only
/// file that includes Embree headers). Embree 3 user geometry: one primitive per box, a bounds
/// callback at build, and an intersect callback at query that hands each primitive whose box the
/// ray segment touches to a visitor. Embree traverses in float, so boxes are padded and the query
/// ray is re-based near the boxes; the visitor does the exact work in double.
///
/// Robust scene flag, ray mask 0xFFFFFFFF, FTZ/DAZ set around every Embree call (and restored),
/// and Embree errors turned into vrf::InternalError.

#include <cstddef>
#include <cstdint>
#include <memory>

#include "vrf/accel/ray.h"
#include "vrf/core/types.h"

namespace vrf::accel {

/// Returns the box of primitive `prim`; `user` is the pointer given to the BoxBvh constructor.
using BoxBoundsFunction = Bounds3f (*)(const void* user, std::uint32_t prim);

/// Called for each primitive whose padded box the query segment touches, in roughly near-to-far
/// order (not sorted). Returns the new far end of the query (a ray parameter): `tFar` unchanged to
/// keep collecting every primitive, or a smaller value to cull what lies behind (closest hit).
using BoxVisitFunction = double (*)(void* user, std::uint32_t prim, double tFar);

/// Build quality of the BVH (Embree's scene build quality).
enum class BvhQuality { Low, Medium, High };

/// Sets MXCSR flush-to-zero and denormals-are-zero for the current thread while alive (Embree's
/// requirement; the kernels also run under it so that every evaluation of a triangle test sees
/// the same arithmetic), and restores the previous mode.
class ScopedFlushDenormals {
 public:
  ScopedFlushDenormals();
  ~ScopedFlushDenormals();
  ScopedFlushDenormals(const ScopedFlushDenormals&) = delete;
  ScopedFlushDenormals& operator=(const ScopedFlushDenormals&) = delete;

 private:
  unsigned saved_ = 0;
};

/// An Embree BVH over `count` boxes. Immutable after construction; queries are thread-safe.
class BoxBvh {
 public:
  /// Builds the BVH; `boxBounds(user, i)` is called (in parallel) for every primitive, and `user`
  /// must stay valid during the constructor only. Throws InternalError on Embree failures.
  BoxBvh(std::uint32_t count, BoxBoundsFunction boxBounds, const void* user,
         BvhQuality quality = BvhQuality::Medium);
  ~BoxBvh();
  BoxBvh(const BoxBvh&) = delete;
  BoxBvh& operator=(const BoxBvh&) = delete;

  /// Visits the primitives whose boxes meet the segment [tNear, tFar] of `ray` (ray.tMin/tMax are
  /// ignored). The visitor may shrink the far end. Thread-safe; no allocation.
  void traverse(const Ray& ray, double tNear, double tFar, BoxVisitFunction visit, void* user) const;

  /// Bounds of all boxes (unpadded).
  const Bounds3f& bounds() const;
  /// Bytes Embree allocated for the BVH (measured with its memory monitor).
  std::size_t memoryBytes() const;
  /// Wall time of the build (rtcCommitScene) in seconds.
  double buildSeconds() const;

  /// Opaque Embree state (declared public only so the C callbacks in the .cpp can name it).
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace vrf::accel
