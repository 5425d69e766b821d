#pragma once
/// \file The values that cross the traversal/shading border (docs/architecture.md, invariant
/// traversal/shading border (I2)): a ray, the interval it spends in one hex cell, and the sink that receives those intervals in ray order.
///
/// A traversal calls sink.accept(interval) once per interval, in increasing tIn, as it finds them.
/// Returning false stops the walk at once: no cell behind the last accepted interval is visited,
/// which is what makes early ray termination pay. Intervals always satisfy
/// ray.tMin <= tIn < tOut <= ray.tMax, and, inside one connected stretch of mesh, the tOut of one
/// interval equals the tIn of the next (bitwise for the face walk, to ~1e-12 relative for the
/// all-hits traversal, whose neighbours compute the shared point from different triangles at edges).
/// Where a ray passes within rounding of an edge, a vertex or the fold line of a split face, cells
/// touched there may get intervals of rounding-error length, and the face walk may split one cell's
/// stretch in two around such a touch; lengths always add up to the chord.

#include <cstdint>
#include <limits>
#include <utility>

#include "vrf/core/types.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::accel {

/// Face index meaning "not known" (an interval clipped by tMin/tMax or found by the all-hits path).
inline constexpr std::uint8_t kNoFace = 0xFF;

/// A ray x(t) = origin + t * direction, restricted to [tMin, tMax]. `direction` must be unit length
/// so that t is a distance (Beer-Lambert uses interval lengths directly).
struct Ray {
  Vec3d origin{Vec3d::Zero()};     ///< World-space start point.
  Vec3d direction{Vec3d::UnitZ()};  ///< Unit direction.
  double tMin = 0.0;               ///< Start of the ray segment of interest.
  double tMax = std::numeric_limits<double>::infinity();  ///< End of the segment of interest.

  /// The point at parameter t.
  Vec3d at(double t) const { return origin + t * direction; }
};

/// The part [tIn, tOut] of a ray that lies inside one hex cell.
struct CellInterval {
  double tIn = 0.0;                ///< Entry parameter (after clipping to tMin).
  double tOut = 0.0;               ///< Exit parameter (after clipping to tMax), > tIn.
  mesh::CellId cell = 0;           ///< The cell (index into HexMesh::cells).
  std::uint8_t entryFace = kNoFace;  ///< Face (0..5, see face_topology.h) the ray enters by.
  std::uint8_t exitFace = kNoFace;   ///< Face the ray leaves by.

  /// Length of the interval (a distance, since the direction is unit).
  double length() const { return tOut - tIn; }
};

/// Receives intervals in ray order. One virtual call per interval; there is no per-sample virtual.
class IntervalSink {
 public:
  virtual ~IntervalSink() = default;
  /// Takes the next interval; returns false to stop the traversal of this ray now.
  virtual bool accept(const CellInterval& interval) = 0;
};

/// Adapts any callable `bool(const CellInterval&)` to an IntervalSink.
template <class Function>
class FunctionSink final : public IntervalSink {
 public:
  /// Wraps `function`, which is called for every interval.
  explicit FunctionSink(Function function) : function_(std::move(function)) {}
  /// Forwards to the wrapped callable.
  bool accept(const CellInterval& interval) override { return function_(interval); }

 private:
  Function function_;
};

/// Builds a FunctionSink from a lambda: `auto sink = makeSink([&](const CellInterval& i) {...});`.
template <class Function>
FunctionSink<Function> makeSink(Function function) {
  return FunctionSink<Function>(std::move(function));
}

}  // namespace vrf::accel
