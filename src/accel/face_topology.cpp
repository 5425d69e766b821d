#include "vrf/accel/face_topology.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <string>
#include <utility>
#include <vector>

#include "vrf/accel/hex_intersect.h"
#include "vrf/core/error.h"
#include "vrf/core/parallel.h"

namespace vrf::accel {
namespace {

/// The four node ids of a face, sorted: the identity of the face whichever cell looks at it.
std::array<mesh::NodeId, 4> sortedFaceNodes(const mesh::Hex& hex, unsigned face) {
  std::array<mesh::NodeId, 4> nodes{};
  for (unsigned i = 0; i < 4; ++i) nodes[i] = hex[kHexFaces[face][i]];
  std::sort(nodes.begin(), nodes.end());
  return nodes;
}

}  // namespace

FaceTopology::FaceTopology(const mesh::HexMesh& mesh) {
  const std::size_t cells = mesh.cells.size();
  const std::size_t faces = cells * 6;
  neighbourCell_.assign(faces, kNoCell);
  neighbourFace_.assign(faces, 0);

  // Bucket every face by its lowest node (a counting sort: two linear passes). Faces that match
  // share their lowest node, so only faces within one bucket need comparing.
  std::vector<std::uint64_t> bucketStart(mesh.points.size() + 1, 0);
  auto lowestNode = [&](std::size_t f) {
    const mesh::Hex& hex = mesh.cells[f / 6];
    const auto& q = kHexFaces[f % 6];
    return std::min(std::min(hex[q[0]], hex[q[1]]), std::min(hex[q[2]], hex[q[3]]));
  };
  for (std::size_t f = 0; f < faces; ++f) ++bucketStart[lowestNode(f) + 1];
  for (std::size_t n = 0; n < mesh.points.size(); ++n) bucketStart[n + 1] += bucketStart[n];
  // 64-bit face references: cells * 6 may pass 2^32.
  std::vector<std::uint64_t> bucketed(faces);
  {
    std::vector<std::uint64_t> fill(bucketStart.begin(), bucketStart.end() - 1);
    for (std::size_t f = 0; f < faces; ++f) bucketed[fill[lowestNode(f)]++] = f;
  }

  std::atomic<std::uint64_t> firstOverShared{~std::uint64_t{0}};
  std::atomic<std::size_t> interior{0};
  parallelForChunks(mesh.points.size(), 1u << 12, [&](std::size_t begin, std::size_t end) {
    std::size_t localInterior = 0;
    // Within a bucket, faces are sorted by (sorted nodes, face index): equal faces become runs,
    // so matching is O(k log k) however many faces share the lowest node (a hex repeated 32,000
    // times made the pairwise comparison quadratic). On a conforming mesh every run has one or
    // two faces, and pairing the two is what pairwise comparison did: the same neighbours.
    std::vector<std::pair<std::array<mesh::NodeId, 4>, std::uint64_t>> keyed;
    for (std::size_t n = begin; n < end; ++n) {
      const std::uint64_t b0 = bucketStart[n];
      const std::uint64_t b1 = bucketStart[n + 1];
      if (b1 - b0 < 2) continue;
      keyed.clear();
      for (std::uint64_t i = b0; i < b1; ++i) {
        const std::uint64_t f = bucketed[i];
        keyed.emplace_back(sortedFaceNodes(mesh.cells[f / 6], static_cast<unsigned>(f % 6)), f);
      }
      std::sort(keyed.begin(), keyed.end());
      for (std::size_t i = 0; i < keyed.size();) {
        std::size_t j = i + 1;
        while (j < keyed.size() && keyed[j].first == keyed[i].first) ++j;
        if (j - i == 2) {
          const std::uint64_t fi = keyed[i].second, fj = keyed[i + 1].second;
          neighbourCell_[fi] = static_cast<mesh::CellId>(fj / 6);
          neighbourFace_[fi] = static_cast<std::uint8_t>(fj % 6);
          neighbourCell_[fj] = static_cast<mesh::CellId>(fi / 6);
          neighbourFace_[fj] = static_cast<std::uint8_t>(fi % 6);
          ++localInterior;
        } else if (j - i > 2) {
          // A third face with the same nodes: the smallest such offender (the run's third face in
          // index order) is remembered for the message.
          std::uint64_t seen = firstOverShared.load();
          const std::uint64_t offender = keyed[i + 2].second;
          while (offender < seen && !firstOverShared.compare_exchange_weak(seen, offender)) {
          }
        }
        i = j;
      }
    }
    interior += localInterior;
  });
  if (firstOverShared.load() != ~std::uint64_t{0}) {
    const std::uint64_t f = firstOverShared.load();
    throwInputError("mesh", "cell " + std::to_string(f / 6) + " face " + std::to_string(f % 6),
                    "face shared by more than two cells (non-conforming mesh)");
  }
  interiorFaces_ = interior.load();
  for (std::size_t f = 0; f < faces; ++f) {
    if (neighbourCell_[f] == kNoCell) {
      boundary_.push_back({static_cast<mesh::CellId>(f / 6), static_cast<std::uint8_t>(f % 6)});
    }
  }
}

std::size_t FaceTopology::memoryBytes() const {
  return neighbourCell_.size() * sizeof(mesh::CellId) + neighbourFace_.size() +
         boundary_.size() * sizeof(CellFace);
}

}  // namespace vrf::accel
