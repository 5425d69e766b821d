#include "vrf/render/framing_points.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace vrf::render {
namespace {

constexpr int kCells = kFramingGridCells;
constexpr int kCorners = kFramingGridCells + 1;

std::size_t cellIndex(int i, int j, int k) {
  return static_cast<std::size_t>(i) + static_cast<std::size_t>(kCells) * (static_cast<std::size_t>(j) +
                                                                           static_cast<std::size_t>(kCells) * static_cast<std::size_t>(k));
}

/// The grid cell along one axis of coordinate `x` in [lower, upper] (a flat extent has one cell).
int cellAlong(float x, float lower, float upper) {
  const double extent = static_cast<double>(upper) - static_cast<double>(lower);
  if (!(extent > 0.0)) return 0;
  const double at = (static_cast<double>(x) - static_cast<double>(lower)) / extent * kCells;
  return std::clamp(static_cast<int>(std::floor(at)), 0, kCells - 1);
}

/// Corner `i` of `kCells` along an axis: the bounds themselves at both ends, exactly.
double cornerAlong(int i, float lower, float upper) {
  if (i == kCells) return upper;
  return static_cast<double>(lower) + (static_cast<double>(upper) - static_cast<double>(lower)) * i / kCells;
}

}  // namespace

FramingOccupancy framingOccupancy(std::span<const Vec3f> points, const Bounds3f& bounds) {
  FramingOccupancy occupancy;
  occupancy.bounds = bounds;
  occupancy.occupied.assign(static_cast<std::size_t>(kCells) * kCells * kCells, 0);
  if (bounds.empty()) return occupancy;
  for (const Vec3f& p : points)
    occupancy.occupied[cellIndex(cellAlong(p.x(), bounds.lower.x(), bounds.upper.x()),
                                 cellAlong(p.y(), bounds.lower.y(), bounds.upper.y()),
                                 cellAlong(p.z(), bounds.lower.z(), bounds.upper.z()))] = 1;
  return occupancy;
}

void mergeFramingOccupancy(FramingOccupancy& occupancy, parallel::Communicator& communicator) {
  communicator.allreduce(std::span<std::uint64_t>(occupancy.occupied), parallel::ReduceOp::Max);
}

std::vector<Vec3d> framingPoints(const FramingOccupancy& occupancy) {
  std::vector<Vec3d> points;
  const Bounds3f& b = occupancy.bounds;
  if (b.empty() || occupancy.occupied.size() != static_cast<std::size_t>(kCells) * kCells * kCells) return points;
  const auto occupied = [&](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= kCells || j >= kCells || k >= kCells) return false;
    return occupancy.occupied[cellIndex(i, j, k)] != 0;
  };
  std::vector<std::uint8_t> corner(static_cast<std::size_t>(kCorners) * kCorners * kCorners, 0);
  for (int k = 0; k < kCells; ++k)
    for (int j = 0; j < kCells; ++j)
      for (int i = 0; i < kCells; ++i) {
        if (!occupied(i, j, k)) continue;
        if (occupied(i - 1, j, k) && occupied(i + 1, j, k) && occupied(i, j - 1, k) && occupied(i, j + 1, k) &&
            occupied(i, j, k - 1) && occupied(i, j, k + 1))
          continue;
        for (int c = 0; c < 8; ++c) {
          const std::size_t ci = static_cast<std::size_t>(i + (c & 1));
          const std::size_t cj = static_cast<std::size_t>(j + ((c >> 1) & 1));
          const std::size_t ck = static_cast<std::size_t>(k + ((c >> 2) & 1));
          corner[ci + kCorners * (cj + kCorners * ck)] = 1;
        }
      }
  for (int k = 0; k < kCorners; ++k)
    for (int j = 0; j < kCorners; ++j)
      for (int i = 0; i < kCorners; ++i)
        if (corner[static_cast<std::size_t>(i) + kCorners * (static_cast<std::size_t>(j) + kCorners * static_cast<std::size_t>(k))])
          points.emplace_back(cornerAlong(i, b.lower.x(), b.upper.x()), cornerAlong(j, b.lower.y(), b.upper.y()),
                              cornerAlong(k, b.lower.z(), b.upper.z()));
  return points;
}

std::vector<Vec3d> meshFramingPoints(std::span<const Vec3f> points, const Bounds3f& bounds,
                                     parallel::Communicator* communicator) {
  FramingOccupancy occupancy = framingOccupancy(points, bounds);
  if (communicator) mergeFramingOccupancy(occupancy, *communicator);
  return framingPoints(occupancy);
}

}  // namespace vrf::render
