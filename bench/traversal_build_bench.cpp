// The face walk's build steps, timed one by one: the per-cell triangle codes (CellGeometry), the
// face-neighbour table (FaceTopology) and the boundary BVH, on a wavy-vortex annulus (vrf's
// default scene flow) or on a mesh file. Wall time and CPU time (all threads) per step, and the
// process's peak RSS before and after. A plain main: prints one table.
//   traversal_build_bench [NR,NTHETA,NZ = 32,256,128 | --input FILE] [--threads N = 2] [--reps R = 1]
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>

#include "vrf/accel/face_topology.h"
#include "vrf/accel/face_walk_traversal.h"
#include "vrf/accel/hex_intersect.h"
#include "vrf/core/parallel.h"
#include "vrf/gen/generator.h"
#include "vrf/io/mesh_reader.h"

namespace {

struct Clocks {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  std::clock_t cpu = std::clock();
};

void report(const char* step, const Clocks& since) {
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - since.wall).count();
  const double cpu = double(std::clock() - since.cpu) / CLOCKS_PER_SEC;
  std::printf("  %-22s wall %7.3f s  cpu %7.3f s\n", step, wall, cpu);
}

double peakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string resolution = "32,256,128";
  std::string input;
  int threads = 2;
  int reps = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--input" && i + 1 < argc) {
      input = argv[++i];
    } else if (arg == "--threads" && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (arg == "--reps" && i + 1 < argc) {
      reps = std::atoi(argv[++i]);
    } else {
      resolution = arg;
    }
  }
  const vrf::ThreadLimit limit(threads);
  vrf::mesh::HexMesh mesh;
  {
    const Clocks start;
    if (input.empty()) {
      vrf::gen::GenerateOptions options;
      options.flow = "wavy-vortex";
      options.resolution = vrf::gen::parseResolution(resolution, {32, 256, 128});
      mesh = vrf::gen::generateMesh(options);
    } else {
      mesh = vrf::io::readMesh(input).mesh;
    }
    std::printf("mesh: %s, %zu cells, %zu nodes; %d threads; peak RSS %.0f MiB\n",
                input.empty() ? ("wavy-vortex " + resolution).c_str() : input.c_str(), mesh.cells.size(),
                mesh.points.size(), vrf::activeThreadCount(), peakRssMiB());
    report("load", start);
  }
  for (int rep = 0; rep < reps; ++rep) {
    std::printf("rep %d\n", rep);
    Clocks start;
    auto geometry = std::make_shared<const vrf::accel::CellGeometry>(mesh);
    report("triangle codes", start);
    start = Clocks();
    const vrf::accel::FaceTopology topology(mesh);
    report("face topology", start);
    std::printf("  %zu boundary faces, %zu interior faces; peak RSS %.0f MiB\n", topology.boundaryFaces().size(),
                topology.interiorFaceCount(), peakRssMiB());
    start = Clocks();
    const vrf::accel::FaceWalkTraversal walk(geometry);
    report("face walk (both)", start);
    std::printf("  face walk: topology %.3f s, boundary BVH %.3f s (%.1f B/cell); peak RSS %.0f MiB\n",
                walk.topologySeconds(), walk.boundaryBvhSeconds(),
                double(walk.boundaryBvhBytes()) / double(mesh.cells.size()), peakRssMiB());
  }
  return 0;
}
