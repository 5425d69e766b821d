#include "vrf/accel/face_topology.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <limits>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "vrf/accel/hex_intersect.h"
#include "vrf/core/error.h"
#include "vrf/core/huge_pages.h"
#include "vrf/core/parallel.h"

namespace vrf::accel {
namespace {

/// The four node ids of a face, sorted (a five-exchange sorting network, branch-free): the
/// identity of the face whichever cell looks at it.
[[gnu::always_inline]] inline std::array<mesh::NodeId, 4> sortedFaceNodes(const mesh::Hex& hex, unsigned face) {
  const auto& q = kHexFaces[face];
  mesh::NodeId a = hex[q[0]], b = hex[q[1]], c = hex[q[2]], d = hex[q[3]];
  const auto order = [](mesh::NodeId& x, mesh::NodeId& y) {
    const mesh::NodeId low = std::min(x, y);
    y = std::max(x, y);
    x = low;
  };
  order(a, b);
  order(c, d);
  order(a, c);
  order(b, d);
  order(b, c);
  return {a, b, c, d};
}

mesh::NodeId lowestFaceNode(const mesh::Hex& hex, unsigned face) {
  const auto& q = kHexFaces[face];
  return std::min(std::min(hex[q[0]], hex[q[1]]), std::min(hex[q[2]], hex[q[3]]));
}

/// Nodes per coarse bin: at least 2^12 (a bin's faces, about six per node, then fit a core's
/// cache while they are sorted by node), and at most 2^14 bins (the histogram stays small).
constexpr unsigned kMinBinShift = 12;
constexpr std::size_t kMaxBins = std::size_t{1} << 14;
/// At most this many cell chunks in the coarse pass (the histogram has one row per chunk), each
/// of at least 2^14 cells.
constexpr std::size_t kMaxCellChunks = 256;
constexpr std::size_t kMinCellChunk = std::size_t{1} << 14;
/// How many faces a mask of faces names (baseline x86-64 has no popcount instruction).
constexpr std::array<std::uint8_t, 64> kFacesInMask = [] {
  std::array<std::uint8_t, 64> counts{};
  for (unsigned m = 0; m < 64; ++m) counts[m] = static_cast<std::uint8_t>(std::popcount(m));
  return counts;
}();
/// Tasks of the fine pass (fixed runs of bins; enough to balance any thread count seen here).
constexpr std::size_t kBinTasks = 256;

/// What matching found, merged over the tasks (sums and minimums: the same in any order).
struct MatchTotals {
  std::atomic<std::size_t> interior{0};
  std::atomic<std::uint64_t> firstOverShared{std::numeric_limits<std::uint64_t>::max()};

  void noteOverShared(std::uint64_t face) {
    std::uint64_t seen = firstOverShared.load();
    while (face < seen && !firstOverShared.compare_exchange_weak(seen, face)) {
    }
  }
};

/// Scratch buffers handed from task to task, so that a build touches about as many fresh pages
/// as there are threads' worth of scratch (fresh pages are what large builds pay most for).
template <typename Scratch>
class ScratchPool {
 public:
  std::unique_ptr<Scratch> take() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return std::make_unique<Scratch>();
    std::unique_ptr<Scratch> scratch = std::move(free_.back());
    free_.pop_back();
    return scratch;
  }
  void give(std::unique_ptr<Scratch> scratch) {
    const std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(scratch));
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<Scratch>> free_;
};

using FaceWord = FaceTopology::FaceWord;

/// The word that names face `face` of `cell` (what the cell across it stores).
FaceWord wordOf(std::uint64_t cell, unsigned face) { return static_cast<FaceWord>(cell << 3 | face); }
/// Where the entry of the face a word names sits in the table.
std::size_t slotOf(FaceWord word) { return std::size_t{word >> 3} * 6 + (word & 7u); }

/// The matching. The coarse pass lists each cell once per bin that holds the lowest node of
/// some of its faces, as an Entry (cell << 6 | mask of those faces): a cell's faces mostly share
/// two or three bins, so this is about a third of the memory of one reference per face. Entry is
/// 32 bits while cell ids fit in 26 bits, else 64.
template <typename Entry>
class FaceMatcher {
 public:
  FaceMatcher(const mesh::HexMesh& mesh, FaceWord* words) : mesh_(mesh), words_(words) {
    const std::size_t nodes = mesh.points.size();
    while ((nodes >> binShift_) >= kMaxBins) ++binShift_;
    bins_ = std::max<std::size_t>(1, (nodes + (std::size_t{1} << binShift_) - 1) >> binShift_);
    const std::size_t cells = mesh.cells.size();
    cellChunk_ = std::max(kMinCellChunk, (cells + kMaxCellChunks - 1) / kMaxCellChunks);
    cellChunks_ = (cells + cellChunk_ - 1) / cellChunk_;
  }

  void run(MatchTotals& totals) {
    const std::size_t cells = mesh_.cells.size();
    if (cells == 0) return;
    // Coarse pass: per cell chunk, how many entries fall in each bin; then each chunk's first
    // slot per bin, chunks in order within a bin, so a bin lists its entries in cell order.
    std::vector<std::size_t> slots(cellChunks_ * bins_, 0);
    parallelForChunks(cells, cellChunk_, [&](std::size_t begin, std::size_t end) {
      std::size_t* row = &slots[begin / cellChunk_ * bins_];
      for (std::size_t c = begin; c < end; ++c) {
        forEachBin(mesh_.cells[c], [&](std::size_t bin, unsigned /*mask*/) { ++row[bin]; });
      }
    });
    binStart_.assign(bins_ + 1, 0);
    for (std::size_t chunk = 0; chunk < cellChunks_; ++chunk)
      for (std::size_t bin = 0; bin < bins_; ++bin) binStart_[bin + 1] += slots[chunk * bins_ + bin];
    for (std::size_t bin = 0; bin < bins_; ++bin) binStart_[bin + 1] += binStart_[bin];
    {
      std::vector<std::size_t> cursor(binStart_.begin(), binStart_.end() - 1);
      for (std::size_t chunk = 0; chunk < cellChunks_; ++chunk) {
        for (std::size_t bin = 0; bin < bins_; ++bin) {
          const std::size_t count = slots[chunk * bins_ + bin];
          slots[chunk * bins_ + bin] = cursor[bin];
          cursor[bin] += count;
        }
      }
    }
    binned_ = std::make_unique_for_overwrite<Entry[]>(binStart_.back());
    adviseHugePages(binned_.get(), binStart_.back() * sizeof(Entry));
    parallelForChunks(cells, cellChunk_, [&](std::size_t begin, std::size_t end) {
      std::size_t* row = &slots[begin / cellChunk_ * bins_];
      for (std::size_t c = begin; c < end; ++c) {
        forEachBin(mesh_.cells[c], [&](std::size_t bin, unsigned mask) {
          binned_[row[bin]++] = static_cast<Entry>((static_cast<Entry>(c) << 6) | mask);
        });
      }
    });
    slots = std::vector<std::size_t>();

    // Fine pass and matching, per bin, in fixed runs of bins.
    const std::size_t binGrain = (bins_ + kBinTasks - 1) / kBinTasks;
    ScratchPool<Scratch> pool;
    parallelForChunks(bins_, binGrain, [&](std::size_t begin, std::size_t end) {
      std::unique_ptr<Scratch> scratch = pool.take();
      std::size_t interior = 0;
      std::uint64_t overShared = std::numeric_limits<std::uint64_t>::max();
      for (std::size_t bin = begin; bin < end; ++bin) matchBin(bin, *scratch, interior, overShared);
      pool.give(std::move(scratch));
      // This run's entries are read no more: their pages go back now, not when all runs are
      // done, so the entries (8 B/cell) and the table being written (24 B/cell) do not peak
      // together.
      releasePages(binned_.get() + binStart_[begin], (binStart_[end] - binStart_[begin]) * sizeof(Entry));
      totals.interior += interior;
      if (overShared != std::numeric_limits<std::uint64_t>::max()) totals.noteOverShared(overShared);
    });
    binned_.reset();
  }

 private:
  /// An open-addressing table of the bin's faces by their four nodes: per slot the three upper
  /// nodes, the lowest (as an offset in the bin) shifted left by 2 above how many faces were
  /// seen on them (0 = empty slot, 1, 2, 3 = more than two), and the word of the first.
  struct Slot {
    std::array<mesh::NodeId, 3> upper;
    std::uint32_t lowestAndSeen;
    FaceWord first;
  };
  struct Scratch {
    std::vector<Slot> slots;
  };

  /// Calls visit(bin, mask) once per distinct bin of the lowest nodes of the cell's faces, with
  /// the mask of the faces whose lowest node lies in it, bins in order of their first face.
  template <typename Visit>
  void forEachBin(const mesh::Hex& hex, Visit&& visit) const {
    std::size_t bins[6];
    for (unsigned f = 0; f < 6; ++f) bins[f] = lowestFaceNode(hex, f) >> binShift_;
    unsigned done = 0;
    for (unsigned f = 0; f < 6; ++f) {
      if ((done >> f) & 1u) continue;
      unsigned mask = 0;
      for (unsigned g = f; g < 6; ++g) mask |= bins[g] == bins[f] ? 1u << g : 0u;
      done |= mask;
      visit(bins[f], mask);
    }
  }

  /// Matches the faces of one bin: each face, in face-index order (entries are in cell
  /// order), is looked up by its nodes; the first on some nodes is written as boundary, the
  /// second pairs with it, a third is over-shared (so the third in face-index order is the one
  /// reported; the table is then thrown away).
  void matchBin(std::size_t bin, Scratch& s, std::size_t& interior, std::uint64_t& overShared) {
    const std::size_t begin = binStart_[bin], end = binStart_[bin + 1];
    if (begin == end) return;
    std::size_t faces = 0;
    for (std::size_t i = begin; i < end; ++i) faces += kFacesInMask[binned_[i] & 63u];
    // At most half full, so a probe ends within a few slots whatever the mesh.
    const unsigned bits = static_cast<unsigned>(std::bit_width(std::max<std::size_t>(faces, 8) - 1)) + 1;
    const std::size_t mask = (std::size_t{1} << bits) - 1;
    s.slots.assign(mask + 1, Slot{});
    Slot* const slots = s.slots.data();
    const std::size_t firstNode = bin << binShift_;
    for (std::size_t i = begin; i < end; ++i) {
      const Entry entry = binned_[i];
      const std::uint64_t cell = entry >> 6;
      const mesh::Hex& hex = mesh_.cells[cell];
      for (unsigned faceMask = static_cast<unsigned>(entry & 63u); faceMask != 0; faceMask &= faceMask - 1) {
        const auto f = static_cast<unsigned>(std::countr_zero(faceMask));
        const std::array<mesh::NodeId, 4> n = sortedFaceNodes(hex, f);
        const FaceWord own = wordOf(cell, f);
        const auto lowest = static_cast<std::uint32_t>(n[0] - firstNode) << 2;
        std::uint64_t h = (std::uint64_t{n[0]} << 32 | n[1]) * 0x9E3779B97F4A7C15ull +
                          (std::uint64_t{n[2]} << 32 | n[3]) * 0xC2B2AE3D27D4EB4Full;
        h ^= h >> 29;
        h *= 0xBF58476D1CE4E5B9ull;
        for (std::size_t k = h >> (64 - bits);; k = (k + 1) & mask) {
          Slot& slot = slots[k];
          const std::uint32_t seen = slot.lowestAndSeen & 3u;
          if (seen == 0) {
            slot = {{n[1], n[2], n[3]}, lowest | 1u, own};
            markBoundary(own);
            break;
          }
          if ((slot.lowestAndSeen & ~3u) != lowest || slot.upper[0] != n[1] || slot.upper[1] != n[2] ||
              slot.upper[2] != n[3])
            continue;
          if (seen == 1) {
            pair(slot.first, own);
            ++interior;
          } else if (seen == 2) {
            overShared = std::min<std::uint64_t>(overShared, slotOf(own));
          }
          if (seen < 3) ++slot.lowestAndSeen;
          break;
        }
      }
    }
  }

  void pair(FaceWord a, FaceWord b) {
    words_[slotOf(a)] = b;
    words_[slotOf(b)] = a;
  }

  void markBoundary(FaceWord face) { words_[slotOf(face)] = FaceTopology::kBoundaryWord; }

  const mesh::HexMesh& mesh_;
  FaceWord* words_;
  unsigned binShift_ = kMinBinShift;
  std::size_t bins_ = 1;
  std::size_t cellChunk_ = kMinCellChunk;
  std::size_t cellChunks_ = 0;
  std::vector<std::size_t> binStart_;
  std::unique_ptr<Entry[]> binned_;  ///< Entries by bin, in cell order within a bin.
};

}  // namespace

FaceTopology::FaceTopology(const mesh::HexMesh& mesh, const FaceTopologyOptions& options) {
  const std::size_t cells = mesh.cells.size();
  requireCellsFit(cells, "mesh");
  faceCount_ = cells * 6;
  built_ = std::make_unique_for_overwrite<FaceWord[]>(faceCount_);
  // 24 bytes per cell written once: fault them in as huge pages (core/huge_pages.h).
  adviseHugePages(built_.get(), faceCount_ * sizeof(FaceWord));
  word_ = built_.get();

  // Every face is in exactly one node's run, so matching writes every entry of the table.
  MatchTotals totals;
  if (cells < (std::size_t{1} << 26) && !options.wideEntries) {
    FaceMatcher<std::uint32_t>(mesh, built_.get()).run(totals);
  } else {
    FaceMatcher<std::uint64_t>(mesh, built_.get()).run(totals);
  }
  if (totals.firstOverShared.load() != std::numeric_limits<std::uint64_t>::max()) {
    const std::uint64_t f = totals.firstOverShared.load();
    throwInputError("mesh", "cell " + std::to_string(f / 6) + " face " + std::to_string(f % 6),
                    "face shared by more than two cells (non-conforming mesh)");
  }
  interiorFaces_ = totals.interior.load();
  collectBoundaryFaces();
}

void FaceTopology::requireCellsFit(std::size_t cells, const std::string& source) {
  if (cells > kMaxFaceTableCells)
    throwInputError(source, std::to_string(cells) + " cells",
                    "more than the face table of one process holds (2^29 = 536870912 cells); split the "
                    "mesh into pieces (vrf partition) and render them with one rank each (mpirun)");
}

namespace {

constexpr std::size_t kCheckChunk = std::size_t{1} << 18;

void checkStoredSizes(std::size_t cells, std::size_t neighbourCells, std::size_t neighbourFaces,
                      const std::string& source) {
  if (neighbourCells != cells * 6 || neighbourFaces != cells * 6)
    throwInputError(source, "face table", "has " + std::to_string(neighbourCells) + " and " +
                                          std::to_string(neighbourFaces) + " entries for " +
                                          std::to_string(cells) + " cells (6 per cell)");
  FaceTopology::requireCellsFit(cells, source);
}

void noteFirst(std::atomic<std::uint64_t>& first, std::uint64_t face) {
  std::uint64_t seen = first.load();
  while (face < seen && !first.compare_exchange_weak(seen, face)) {
  }
}

/// The stored arrays' words, written to `words` (which may be `cells` itself: each entry is read
/// before its word is written). An entry whose neighbour is not a cell or whose face is not 0..5
/// is noted in `firstBad` and written as a boundary word, which no face names back, so the
/// mutual check then flags whoever points at it, as the check on the two arrays did.
void packStored(std::size_t faceCount, const mesh::CellId* cells, const std::uint8_t* faces, FaceWord* words,
                std::atomic<std::uint64_t>& firstBad) {
  const std::size_t cellCount = faceCount / 6;
  parallelForChunks(faceCount, kCheckChunk, [&](std::size_t begin, std::size_t end) {
    std::uint64_t bad = std::numeric_limits<std::uint64_t>::max();
    for (std::size_t f = begin; f < end; ++f) {
      const mesh::CellId other = cells[f];
      const std::uint8_t face = faces[f];
      const bool valid = other < cellCount && face < 6;
      if (other != kNoCell && !valid) bad = std::min<std::uint64_t>(bad, f);
      words[f] = valid ? wordOf(other, face) : FaceTopology::kBoundaryWord;
    }
    if (bad != std::numeric_limits<std::uint64_t>::max()) noteFirst(firstBad, bad);
  });
}

}  // namespace

FaceTopology FaceTopology::fromStored(std::size_t cells, std::span<const mesh::CellId> neighbourCells,
                                      std::span<const std::uint8_t> neighbourFaces, const std::string& source) {
  checkStoredSizes(cells, neighbourCells.size(), neighbourFaces.size(), source);
  FaceTopology topology;
  topology.faceCount_ = cells * 6;
  topology.built_ = std::make_unique_for_overwrite<FaceWord[]>(topology.faceCount_);
  adviseHugePages(topology.built_.get(), topology.faceCount_ * sizeof(FaceWord));
  topology.word_ = topology.built_.get();
  std::atomic<std::uint64_t> firstBad{std::numeric_limits<std::uint64_t>::max()};
  packStored(topology.faceCount_, neighbourCells.data(), neighbourFaces.data(), topology.built_.get(), firstBad);
  topology.checkStored(firstBad.load(), source);
  return topology;
}

FaceTopology FaceTopology::fromStored(std::size_t cells, std::vector<mesh::CellId>&& neighbourCells,
                                      std::vector<std::uint8_t>&& neighbourFaces, const std::string& source) {
  static_assert(std::is_same_v<mesh::CellId, FaceWord>, "the words are packed into the neighbour cells' buffer");
  checkStoredSizes(cells, neighbourCells.size(), neighbourFaces.size(), source);
  FaceTopology topology;
  topology.faceCount_ = cells * 6;
  topology.stored_ = std::move(neighbourCells);
  topology.word_ = topology.stored_.data();
  std::atomic<std::uint64_t> firstBad{std::numeric_limits<std::uint64_t>::max()};
  packStored(topology.faceCount_, topology.stored_.data(), neighbourFaces.data(), topology.stored_.data(), firstBad);
  std::vector<std::uint8_t>().swap(neighbourFaces);  // packed: its 6 bytes per cell go back now
  topology.checkStored(firstBad.load(), source);
  return topology;
}

void FaceTopology::checkStored(std::uint64_t firstBadEntry, const std::string& source) {
  // A table the walk can trust: every neighbour a cell of the mesh, every face number 0..5 (both
  // checked while packing), and every pairing mutual (the walk steps back across the face it
  // came in by). The first face that breaks it, in (cell, face) order, is reported.
  std::atomic<std::uint64_t> firstBad{firstBadEntry};
  std::atomic<std::size_t> boundaryFaces{0};
  const FaceWord* words = word_;
  parallelForChunks(faceCount_, kCheckChunk, [&](std::size_t begin, std::size_t end) {
    std::size_t boundary = 0;
    for (std::size_t f = begin; f < end; ++f) {
      const FaceWord word = words[f];
      if (word == kBoundaryWord) {
        ++boundary;
        continue;
      }
      if (words[slotOf(word)] != wordOf(f / 6, static_cast<unsigned>(f % 6))) {
        noteFirst(firstBad, f);
        break;
      }
    }
    boundaryFaces += boundary;
  });
  if (const std::uint64_t f = firstBad.load(); f != std::numeric_limits<std::uint64_t>::max())
    throwInputError(source, "face table: cell " + std::to_string(f / 6) + " face " + std::to_string(f % 6),
                    "names a neighbour that is not a cell of the mesh or does not name it back");
  interiorFaces_ = (faceCount_ - boundaryFaces.load()) / 2;
  collectBoundaryFaces();
}

void FaceTopology::collectBoundaryFaces() {
  const std::size_t cells = faceCount_ / 6;
  // Boundary faces in (cell, face) order: counted per fixed chunk of cells, then each chunk
  // writes from its own offset.
  constexpr std::size_t kBoundaryChunk = std::size_t{1} << 16;
  std::vector<std::size_t> chunkStart((cells + kBoundaryChunk - 1) / kBoundaryChunk + 1, 0);
  parallelForChunks(cells, kBoundaryChunk, [&](std::size_t begin, std::size_t end) {
    std::size_t count = 0;
    for (std::size_t f = begin * 6; f < end * 6; ++f) count += word_[f] == kBoundaryWord ? 1 : 0;
    chunkStart[begin / kBoundaryChunk + 1] = count;
  });
  for (std::size_t i = 1; i < chunkStart.size(); ++i) chunkStart[i] += chunkStart[i - 1];
  boundary_.resize(chunkStart.back());
  parallelForChunks(cells, kBoundaryChunk, [&](std::size_t begin, std::size_t end) {
    CellFace* out = boundary_.data() + chunkStart[begin / kBoundaryChunk];
    for (std::size_t f = begin * 6; f < end * 6; ++f) {
      if (word_[f] == kBoundaryWord) {
        *out++ = {static_cast<mesh::CellId>(f / 6), static_cast<std::uint8_t>(f % 6)};
      }
    }
  });
}

std::vector<mesh::CellId> FaceTopology::neighbourCellArray() const {
  std::vector<mesh::CellId> cells(faceCount_);
  parallelForChunks(faceCount_, kCheckChunk, [&](std::size_t begin, std::size_t end) {
    for (std::size_t f = begin; f < end; ++f) cells[f] = word_[f] == kBoundaryWord ? kNoCell : word_[f] >> 3;
  });
  return cells;
}

std::vector<std::uint8_t> FaceTopology::neighbourFaceArray() const {
  std::vector<std::uint8_t> faces(faceCount_);
  parallelForChunks(faceCount_, kCheckChunk, [&](std::size_t begin, std::size_t end) {
    for (std::size_t f = begin; f < end; ++f)
      faces[f] = word_[f] == kBoundaryWord ? std::uint8_t{0} : static_cast<std::uint8_t>(word_[f] & 7u);
  });
  return faces;
}

std::size_t FaceTopology::memoryBytes() const {
  return faceCount_ * sizeof(FaceWord) + boundary_.size() * sizeof(CellFace);
}

}  // namespace vrf::accel
