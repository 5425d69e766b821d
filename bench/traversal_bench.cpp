// Ray-cell traversal throughput on a jittered 100^3 hex box (1M cells): build times, bytes per
// cell, and single-thread intervals per second for the face walk (b) and all-hits (a), with an
// orthographic and a perspective 512x512 camera. A plain main: prints one table.
//   traversal_bench [cells per side = 100] [image size = 512] [all-hits pixel stride = 2]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "vrf/accel/all_hits_traversal.h"
#include "vrf/accel/face_walk_traversal.h"
#include "vrf/core/parallel.h"
#include "vrf/mesh/mesh_validation.h"

namespace {

using vrf::Vec3d;
using vrf::accel::CellInterval;
using vrf::accel::Ray;

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

/// Unit box of n^3 hexes, nodes x fastest, interior nodes jittered by +-0.2 h.
vrf::mesh::HexMesh jitteredBox(int n) {
  vrf::mesh::HexMesh m;
  const double h = 1.0 / n;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> jitter(-0.2 * h, 0.2 * h);
  m.points.reserve(std::size_t(n + 1) * (n + 1) * (n + 1));
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        Vec3d p(i * h, j * h, k * h);
        if (i > 0 && j > 0 && k > 0 && i < n && j < n && k < n) {
          p += Vec3d(jitter(rng), jitter(rng), jitter(rng));
        }
        m.points.push_back(p.cast<float>());
      }
  auto node = [&](int i, int j, int k) {
    return static_cast<vrf::mesh::NodeId>(i + (n + 1) * (j + (n + 1) * k));
  };
  m.cells.reserve(std::size_t(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        vrf::mesh::Hex hex{};
        for (int c = 0; c < 8; ++c) {
          const auto& o = vrf::mesh::kHexCorner[c];
          hex[c] = node(i + o[0], j + o[1], k + o[2]);
        }
        m.cells.push_back(hex);
      }
  return m;
}

/// 512x512 rays: orthographic along a fixed oblique direction covering the cube, or perspective
/// from a point at distance 2.5 with a 40 degree field of view, both looking at the centre.
std::vector<Ray> cameraRays(bool perspective, int size) {
  const Vec3d center(0.5, 0.5, 0.5);
  const Vec3d forward = Vec3d(0.57, 0.60, 0.56).normalized();
  const Vec3d right = forward.cross(Vec3d::UnitZ()).normalized();
  const Vec3d up = right.cross(forward);
  std::vector<Ray> rays;
  rays.reserve(std::size_t(size) * size);
  const double halfWidth = perspective ? std::tan(20.0 * 3.14159265358979 / 180.0) : 0.9;
  const Vec3d eye = center - 2.5 * forward;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double u = (2.0 * (x + 0.5) / size - 1.0) * halfWidth;
      const double v = (2.0 * (y + 0.5) / size - 1.0) * halfWidth;
      Ray r;
      if (perspective) {
        r.origin = eye;
        r.direction = (forward + u * right + v * up).normalized();
      } else {
        r.origin = center - 3.0 * forward + u * right + v * up;
        r.direction = forward;
      }
      rays.push_back(r);
    }
  return rays;
}

struct Run {
  double seconds = 0.0;
  double length = 0.0;
  vrf::accel::TraversalStats stats;
};

Run trace(const vrf::accel::CellTraversal& traversal, const std::vector<Ray>& rays, int stride) {
  Run run;
  auto sink = vrf::accel::makeSink([&](const CellInterval& i) {
    run.length += i.length();
    return true;
  });
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < rays.size(); i += static_cast<std::size_t>(stride)) {
    traversal.intervals(rays[i], sink, run.stats);
  }
  run.seconds = seconds(start);
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 100;
  const int size = argc > 2 ? std::atoi(argv[2]) : 512;
  const int stride = argc > 3 ? std::atoi(argv[3]) : 2;
  std::printf("mesh: jittered %d^3 box (%d cells); image %dx%d; %d threads for builds\n", n,
              n * n * n, size, size, vrf::activeThreadCount());

  auto t0 = std::chrono::steady_clock::now();
  const vrf::mesh::HexMesh mesh = jitteredBox(n);
  std::printf("generate mesh: %.3f s, mesh %.1f B/cell\n", seconds(t0),
              double(mesh.memoryBytes()) / double(mesh.cellCount()));
  double minJacobian = 1.0;
  for (vrf::mesh::CellId c = 0; c < mesh.cellCount(); c += 997) {
    minJacobian = std::min(minJacobian, vrf::mesh::minScaledCornerJacobian(mesh, c));
  }
  std::printf("min scaled corner Jacobian (sampled): %.3f\n", minJacobian);

  t0 = std::chrono::steady_clock::now();
  auto geometry = std::make_shared<const vrf::accel::CellGeometry>(mesh);
  const double geometrySeconds = seconds(t0);
  t0 = std::chrono::steady_clock::now();
  const vrf::accel::FaceWalkTraversal walk(geometry);
  const double walkSeconds = seconds(t0);
  t0 = std::chrono::steady_clock::now();
  const vrf::accel::AllHitsTraversal allHits(geometry);
  const double allSeconds = seconds(t0);
  const double cells = double(mesh.cellCount());
  std::printf("build: triangle codes %.3f s | face walk %.3f s (topology %.3f s, boundary BVH of %zu "
              "triangles %.3f s) | all-hits BVH %.3f s (commit %.3f s)\n",
              geometrySeconds, walkSeconds, walk.topologySeconds(),
              walk.topology().boundaryFaces().size() * 2, walk.boundaryBvhSeconds(), allSeconds,
              allHits.buildSeconds());
  std::printf("bytes/cell: face walk %.1f (triangle codes 16, neighbour table %.1f, boundary BVH %.1f) "
              "| all-hits %.1f (BVH %.1f)\n",
              double(walk.memoryBytes()) / cells, double(walk.topology().memoryBytes()) / cells,
              double(walk.boundaryBvhBytes()) / cells, double(allHits.memoryBytes()) / cells,
              double(allHits.memoryBytes() - geometry->memoryBytes()) / cells);

  for (bool perspective : {false, true}) {
    const std::vector<Ray> rays = cameraRays(perspective, size);
    const Run b = trace(walk, rays, 1);
    const Run bSub = trace(walk, rays, stride);
    const Run a = trace(allHits, rays, stride);
    const char* camera = perspective ? "perspective" : "orthographic";
    std::printf("%s, face walk (b): %llu rays, %llu intervals in %.3f s = %.2f M intervals/s "
                "(1 thread), %.2f intervals/ray, fallbacks %llu, entry searches %llu\n",
                camera, static_cast<unsigned long long>(b.stats.rays), static_cast<unsigned long long>(b.stats.intervals),
                b.seconds, double(b.stats.intervals) / b.seconds * 1e-6,
                double(b.stats.intervals) / double(b.stats.rays),
                static_cast<unsigned long long>(b.stats.fallbacks), static_cast<unsigned long long>(b.stats.entrySearches));
    std::printf("%s, all hits (a): %llu rays (every %d), %llu intervals in %.3f s = %.2f M "
                "intervals/s (1 thread), %.2f cell visits per interval\n",
                camera, static_cast<unsigned long long>(a.stats.rays), stride,
                static_cast<unsigned long long>(a.stats.intervals), a.seconds,
                double(a.stats.intervals) / a.seconds * 1e-6,
                double(a.stats.cellVisits) / double(a.stats.intervals));
    std::printf("%s, same rays: total length (b) %.9f vs (a) %.9f, intervals %llu vs %llu\n",
                camera, bSub.length, a.length, static_cast<unsigned long long>(bSub.stats.intervals),
                static_cast<unsigned long long>(a.stats.intervals));
  }
  return 0;
}
