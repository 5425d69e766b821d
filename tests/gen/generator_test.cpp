// Mesh shapes and the dataset generator: counts, node sharing (watertight face pairing),
// positions on circles and spheres, positive Jacobians with jitter, determinism, and the
// streaming path (VtuGrid callbacks, writeVtu -> parseVtu) equal to the in-memory mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>

#include "support/temp_directory.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/gen/generator.h"
#include "vrf/gen/mesh_shapes.h"
#include "vrf/io/vtu_reader.h"
#include "vrf/mesh/mesh_validation.h"

namespace vrf::gen {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

using Face = std::array<std::uint64_t, 4>;
constexpr std::array<std::array<int, 4>, 6> kFaces{{{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};

/// Faces used by exactly one cell (the boundary); throws in the test if any face has > 2 cells.
std::vector<Face> boundaryFaces(const MeshShape& shape) {
  std::map<Face, int> count;
  for (std::uint64_t c = 0; c < shape.cellCount(); ++c) {
    const CellNodes nodes = shape.cell(c);
    for (const auto& f : kFaces) {
      Face key{nodes[static_cast<std::size_t>(f[0])], nodes[static_cast<std::size_t>(f[1])],
               nodes[static_cast<std::size_t>(f[2])], nodes[static_cast<std::size_t>(f[3])]};
      std::sort(key.begin(), key.end());
      ++count[key];
    }
  }
  std::vector<Face> out;
  for (const auto& [face, n] : count) {
    EXPECT_LE(n, 2);
    if (n == 1) out.push_back(face);
  }
  return out;
}

mesh::HexMesh asMesh(const MeshShape& shape, double jitter = 0.0, std::uint64_t seed = 1) {
  mesh::HexMesh m;
  for (std::uint64_t n = 0; n < shape.nodeCount(); ++n) m.points.push_back(jitteredNode(shape, n, jitter, seed).cast<float>());
  for (std::uint64_t c = 0; c < shape.cellCount(); ++c) {
    const CellNodes ids = shape.cell(c);
    mesh::Hex hex;
    for (std::size_t k = 0; k < 8; ++k) hex[k] = static_cast<mesh::NodeId>(ids[k]);
    m.cells.push_back(hex);
  }
  return m;
}

/// Every node is used, ids are in range, and all corner Jacobians are positive.
double checkTopologyAndJacobians(const MeshShape& shape, double jitter = 0.0, std::uint64_t seed = 1) {
  const mesh::HexMesh m = asMesh(shape, jitter, seed);
  std::vector<int> used(m.points.size(), 0);
  for (const mesh::Hex& h : m.cells)
    for (const mesh::NodeId id : h) {
      EXPECT_LT(id, m.points.size());
      if (id < used.size()) used[id] = 1;
    }
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0) << "unused nodes";
  double smallest = 1.0;
  for (mesh::CellId c = 0; c < m.cells.size(); ++c) smallest = std::min(smallest, mesh::minScaledCornerJacobian(m, c));
  EXPECT_GT(smallest, 0.0);
  EXPECT_TRUE(mesh::validateMesh(m).clean());
  return smallest;
}

TEST(MeshShapes, BoxCountsPositionsAndBoundary) {
  const auto box = makeBoxShape({0, 0, 0}, {2, 3, 4}, {2, 3, 4});
  EXPECT_EQ(box->nodeCount(), 3u * 4u * 5u);
  EXPECT_EQ(box->cellCount(), 24u);
  EXPECT_EQ(box->node(59), Vec3d(2, 3, 4));
  EXPECT_EQ(box->cell(0), (CellNodes{0, 1, 4, 3, 12, 13, 16, 15}));
  EXPECT_EQ(checkTopologyAndJacobians(*box), 1.0);  // unit cubes
  EXPECT_EQ(boundaryFaces(*box).size(), 2u * (6 + 8 + 12));
  EXPECT_FALSE(box->onBoundary(1 + 3 * (1 + 4 * 1)));
  EXPECT_TRUE(box->onBoundary(1 + 3 * (1 + 4 * 0)));
  EXPECT_EQ(box->localSize(0), 1.0);
}

TEST(MeshShapes, AnnulusNodesOnCirclesSeamSharedAndCellsPositive) {
  const double r1 = 0.875, r2 = 1.0, height = 1.0;
  const int nr = 3, nt = 16, nz = 4;
  const auto annulus = makeAnnulusShape(r1, r2, height, {nr, nt, nz});
  EXPECT_EQ(annulus->nodeCount(), 4u * 16u * 5u);
  EXPECT_EQ(annulus->cellCount(), 3u * 16u * 4u);
  for (std::uint64_t n = 0; n < annulus->nodeCount(); ++n) {
    const Vec3d x = annulus->node(n);
    const double expected = r1 + (r2 - r1) * static_cast<double>(n % 4) / nr;
    EXPECT_NEAR(std::hypot(x.x(), x.y()), expected, 1e-15);
  }
  checkTopologyAndJacobians(*annulus);
  // Boundary faces are on the walls and the end plates only: no seam at θ = 0.
  const auto faces = boundaryFaces(*annulus);
  EXPECT_EQ(faces.size(), 2u * nt * nz + 2u * nr * nt);
  for (const Face& f : faces) {
    const Vec3d c = 0.25 * (annulus->node(f[0]) + annulus->node(f[1]) + annulus->node(f[2]) + annulus->node(f[3]));
    const double r = std::hypot(c.x(), c.y());
    EXPECT_TRUE(c.z() < 1e-12 || c.z() > height - 1e-12 || r < r1 + 1e-12 || r > r2 * std::cos(kPi / nt) - 1e-12)
        << c.transpose();
  }
  // The last cell around closes onto the first column of nodes.
  const CellNodes last = annulus->cell(static_cast<std::uint64_t>(nr) * (nt - 1));
  EXPECT_EQ(last[2], 1u);  // node (i=1, j=0, k=0)
}

TEST(MeshShapes, ShellIsWatertightAndSharesPatchNodes) {
  const int n = 4, nR = 3;
  const auto shell = makeShellShape(1.0, 3.0, n, nR);
  EXPECT_EQ(shell->nodeCount(), static_cast<std::uint64_t>((nR + 1) * (6 * n * n + 2)));
  EXPECT_EQ(shell->cellCount(), static_cast<std::uint64_t>(nR * 6 * n * n));
  for (std::uint64_t id = 0; id < shell->nodeCount(); ++id)
    EXPECT_NEAR(shell->node(id).norm(), 1.0 + 2.0 * static_cast<double>(id / (6 * n * n + 2)) / nR, 1e-14);
  // Distinct nodes: no two ids at the same place (patch edges are shared, not duplicated).
  std::set<std::array<long, 3>> places;
  for (std::uint64_t id = 0; id < shell->nodeCount(); ++id) {
    const Vec3d x = shell->node(id) * 1e6;
    places.insert({std::lround(x.x()), std::lround(x.y()), std::lround(x.z())});
  }
  EXPECT_EQ(places.size(), shell->nodeCount());
  const auto faces = boundaryFaces(*shell);
  EXPECT_EQ(faces.size(), 2u * 6 * n * n);
  for (const Face& f : faces) {
    const double r = shell->node(f[0]).norm();
    EXPECT_TRUE(std::abs(r - 1.0) < 1e-12 || std::abs(r - 3.0) < 1e-12);
    for (const std::uint64_t id : f) EXPECT_NEAR(shell->node(id).norm(), r, 1e-12);
  }
  checkTopologyAndJacobians(*shell);
}

TEST(MeshShapes, BallIsWatertightWithTheSphereAsItsOnlyBoundary) {
  const int n = 4, nR = 3;
  const auto ball = makeBallShape(2.0, n, nR);
  EXPECT_EQ(ball->nodeCount(), static_cast<std::uint64_t>((n + 1) * (n + 1) * (n + 1) + nR * (6 * n * n + 2)));
  EXPECT_EQ(ball->cellCount(), static_cast<std::uint64_t>(n * n * n + nR * 6 * n * n));
  const auto faces = boundaryFaces(*ball);
  EXPECT_EQ(faces.size(), 6u * n * n);
  for (const Face& f : faces)
    for (const std::uint64_t id : f) {
      EXPECT_NEAR(ball->node(id).norm(), 2.0, 1e-12);
      EXPECT_TRUE(ball->onBoundary(id));
    }
  std::uint64_t boundary = 0;
  for (std::uint64_t id = 0; id < ball->nodeCount(); ++id) boundary += ball->onBoundary(id);
  EXPECT_EQ(boundary, static_cast<std::uint64_t>(6 * n * n + 2));
  checkTopologyAndJacobians(*ball);
}

TEST(MeshShapes, MaximalJitterKeepsEveryCornerJacobianPositive) {
  const std::vector<std::unique_ptr<MeshShape>> shapes = [] {
    std::vector<std::unique_ptr<MeshShape>> s;
    s.push_back(makeBoxShape({0, 0, 0}, {3, 1, 1}, {9, 3, 3}));
    s.push_back(makeBoxShape({0, 0, 0}, {1, 1, 1}, {2, 10, 3}));  // anisotropic cells
    s.push_back(makeAnnulusShape(0.875, 1.0, 1.0, {4, 8, 6}));      // coarse: strongly curved cells
    s.push_back(makeAnnulusShape(0.875, 1.0, 1.0, {6, 64, 8}));
    s.push_back(makeShellShape(1.0, 3.0, 3, 4));
    s.push_back(makeShellShape(1.0, 1.2, 8, 3));
    s.push_back(makeBallShape(2.0, 3, 2));
    s.push_back(makeBallShape(2.0, 8, 5));
    return s;
  }();
  for (std::size_t i = 0; i < shapes.size(); ++i)
    for (const std::uint64_t seed : {1u, 2u, 99u}) {
      SCOPED_TRACE("shape " + std::to_string(i) + " seed " + std::to_string(seed));
      // Jitter may lower the worst scaled corner Jacobian, but only by a bounded factor.
      const double smallest = checkTopologyAndJacobians(*shapes[i], kMaxJitter, seed);
      EXPECT_GT(smallest, 0.2 * checkTopologyAndJacobians(*shapes[i]));
    }
}

TEST(MeshShapes, JitterIsBoundedUniformSeededAndSparesTheBoundary) {
  const auto shape = makeAnnulusShape(0.875, 1.0, 1.0, {4, 32, 8});
  constexpr double kFraction = 0.1;
  std::uint64_t moved = 0, movedByOtherSeed = 0;
  double sumAbsOffset = 0.0, largestOffset = 0.0;
  for (std::uint64_t id = 0; id < shape->nodeCount(); ++id) {
    const Vec3d base = shape->node(id);
    const Vec3d a = jitteredNode(*shape, id, kFraction, 7);
    if (shape->onBoundary(id)) {
      EXPECT_EQ(a, base);
      EXPECT_EQ(jitteredNode(*shape, id, kFraction, 8), base);
      continue;
    }
    // Each component moves by fraction·localSize times a number uniform in [-1, 1).
    const Vec3d unit = (a - base) / (kFraction * shape->localSize(id));
    EXPECT_LE(unit.cwiseAbs().maxCoeff(), 1.0 + 1e-9);
    sumAbsOffset += unit.cwiseAbs().sum();
    largestOffset = std::max(largestOffset, unit.cwiseAbs().maxCoeff());
    moved += a != base;
    movedByOtherSeed += a != jitteredNode(*shape, id, kFraction, 8);
  }
  const std::uint64_t interior = 3u * 32u * 7u;  // nr - 1 radial, all ntheta around, nz - 1 axial
  EXPECT_EQ(moved, interior);
  EXPECT_EQ(movedByOtherSeed, interior);  // another seed moves every interior node elsewhere
  // Uniform on [-1, 1): E|offset| = 1/2 with standard error 0.29/sqrt(3·672) = 0.0065; the
  // largest of 2016 draws is within 0.01 of 1 unless the generator is badly broken.
  EXPECT_NEAR(sumAbsOffset / (3.0 * double(interior)), 0.5, 0.03);
  EXPECT_GT(largestOffset, 0.99);
}

TEST(Generator, SameSeedGivesTheSameMeshAndAnotherSeedADifferentOne) {
  GenerateOptions o;
  o.flow = "abc";
  o.resolution = std::array<int, 3>{5, 4, 3};
  o.jitter = 0.1;
  o.seed = 42;
  const mesh::HexMesh first = Dataset(o).toMesh(), again = Dataset(o).toMesh();
  o.seed = 43;
  const mesh::HexMesh other = Dataset(o).toMesh();
  ASSERT_EQ(first.nodeCount(), 6u * 5u * 4u);
  std::uint64_t differing = 0;
  for (std::size_t n = 0; n < first.nodeCount(); ++n) {
    EXPECT_EQ(first.points[n], again.points[n]) << "node " << n;
    differing += first.points[n] != other.points[n];
  }
  EXPECT_EQ(differing, 4u * 3u * 2u);  // exactly the interior nodes
}

TEST(MeshShapes, BadResolutionsAreInputErrors) {
  FlowDomain annulus;
  annulus.shape = DomainShape::Annulus;
  annulus.innerRadius = 1;
  annulus.outerRadius = 2;
  EXPECT_THROW(makeShape(annulus, {4, 2, 4}), InputError);
  EXPECT_THROW(makeShape(annulus, {0, 8, 4}), InputError);
  FlowDomain shell;
  shell.shape = DomainShape::SphericalShell;
  EXPECT_THROW(makeShape(shell, {4, 5, 4}), InputError);
  FlowDomain box;
  EXPECT_THROW(makeShape(box, {1 << 20, 1 << 20, 2}), InputError);  // more cells than a mesh holds
}

TEST(Generator, ParsesResolutionAndPrecision) {
  EXPECT_EQ(parseResolution("4,5,6", {16, 256, 128}), (std::array<int, 3>{4, 5, 6}));
  EXPECT_EQ(parseResolution("8", {16, 256, 128}), (std::array<int, 3>{8, 128, 64}));
  EXPECT_EQ(parseResolution("1", {16, 16, 8}), (std::array<int, 3>{1, 1, 1}));
  for (const char* bad : {"0", "4,x,6", "4,5", "-3", "", "4,5,6,7", "2.5"})
    EXPECT_THROW(parseResolution(bad, {16, 16, 16}), InputError) << bad;
  EXPECT_EQ(parsePrecision("float64"), ScalarType::Float64);
  EXPECT_THROW(parsePrecision("double"), InputError);
}

TEST(Generator, RejectsBadOptions) {
  GenerateOptions o;
  o.jitter = 0.5;
  EXPECT_THROW(Dataset{o}, InputError);
  o.jitter = 0.0;
  o.flow = "nope";
  EXPECT_THROW(Dataset{o}, InputError);
  o.flow = "stokes-sphere";
  o.resolution = std::array<int, 3>{3, 4, 2};
  EXPECT_THROW(Dataset{o}, InputError);
}

TEST(Generator, InMemoryMeshCarriesExactFieldsAtStoredNodes) {
  GenerateOptions o;
  o.flow = "taylor-vortex";
  o.resolution = std::array<int, 3>{4, 24, 8};
  o.jitter = 0.1;
  o.gradient = true;
  const Dataset dataset(o);
  const mesh::HexMesh m = dataset.toMesh();
  EXPECT_EQ(m.nodeCount(), 5u * 24u * 9u);
  EXPECT_EQ(m.cellCount(), 4u * 24u * 8u);
  const mesh::DataArray* velocity = m.pointData.find(kVelocityArray);
  const mesh::DataArray* gradient = m.pointData.find(kGradientArray);
  ASSERT_NE(velocity, nullptr);
  ASSERT_NE(gradient, nullptr);
  EXPECT_EQ(velocity->components, 3);
  EXPECT_EQ(gradient->components, 9);
  // Bitwise: Dataset::position() rounds every component to the stored float, so the fields are
  // evaluated at the stored point (Float32PositionsAreRoundedInEveryComponent).
  for (std::size_t n = 0; n < m.nodeCount(); n += 7) {
    const Vec3d x = m.points[n].cast<double>();
    const Vec3d u = dataset.flow().velocity(x);
    const Mat3d j = dataset.flow().gradient(x);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(velocity->at(n, c), static_cast<float>(u[c]));
    for (int c = 0; c < 9; ++c) EXPECT_EQ(gradient->at(n, c), static_cast<float>(j(c / 3, c % 3)));
  }
  // Height Gamma*d = 1 with default Gamma 8 and d = 0.125.
  EXPECT_NEAR(m.bounds().upper.z(), 1.0f, 1e-6f);
  EXPECT_TRUE(mesh::validateMesh(m).clean());
}

TEST(Generator, Float32PositionsAreRoundedInEveryComponent) {
  // Each component of Dataset::position() is the stored float coordinate, exactly: the fields are
  // evaluated where the points are stored. Before, Release rounded only z.
  GenerateOptions o;
  o.flow = "abc";
  o.resolution = std::array<int, 3>{6, 5, 4};
  o.jitter = 0.12;
  const Dataset dataset(o);
  const mesh::HexMesh m = dataset.toMesh();
  std::size_t unrounded = 0;
  for (std::size_t n = 0; n < m.nodeCount(); ++n) {
    const Vec3d p = dataset.position(n);
    for (int i = 0; i < 3; ++i) {
      const volatile float f = static_cast<float>(p[i]);
      if (static_cast<double>(f) != p[i] || static_cast<double>(m.points[n][i]) != p[i]) ++unrounded;
    }
  }
  EXPECT_EQ(unrounded, 0u) << "of " << 3 * m.nodeCount() << " components";
}

TEST(Generator, StoredAbcFieldsMatchTheFormulaWrittenHere) {
  // ABC flow with A = sqrt 3, B = sqrt 2, C = 1 (docs/model.md §4.8), evaluated here, not by the
  // flow under test, at the stored float position. The field is evaluated at that very point
  // (Float32PositionsAreRoundedInEveryComponent), so one rounding separates the stored value
  // from the formula: the value's own to float, 2^-24·|v| <= 2^-24·(A + B + C).
  GenerateOptions o;
  o.flow = "abc";
  o.resolution = std::array<int, 3>{6, 5, 4};
  o.jitter = 0.12;
  o.gradient = true;
  const mesh::HexMesh m = Dataset(o).toMesh();
  const mesh::DataArray* velocity = m.pointData.find(kVelocityArray);
  const mesh::DataArray* gradient = m.pointData.find(kGradientArray);
  ASSERT_NE(velocity, nullptr);
  ASSERT_NE(gradient, nullptr);
  const double a = std::sqrt(3.0), b = std::sqrt(2.0), c = 1.0;
  const double bound = 0x1p-24 * (a + b + c) * 1.01;
  for (std::size_t n = 0; n < m.nodeCount(); ++n) {
    const double x = m.points[n].x(), y = m.points[n].y(), z = m.points[n].z();
    const double u[3] = {a * std::sin(z) + c * std::cos(y), b * std::sin(x) + a * std::cos(z),
                         c * std::sin(y) + b * std::cos(x)};
    const double j[9] = {0.0, -c * std::sin(y), a * std::cos(z),  //
                         b * std::cos(x), 0.0, -a * std::sin(z),  //
                         -b * std::sin(x), c * std::cos(y), 0.0};
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(velocity->at(n, k), u[k], bound) << "node " << n;
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(gradient->at(n, k), j[k], bound) << "node " << n;
  }
}

/// Calls a producer over [0, tuples) in a few uneven chunks and concatenates the bytes.
std::vector<std::byte> produce(const io::VtuArray& array) {
  std::vector<std::byte> out(array.tuples * static_cast<std::uint64_t>(array.components) * scalarSize(array.type));
  const std::uint64_t tupleBytes = out.size() / std::max<std::uint64_t>(1, array.tuples);
  for (std::uint64_t b = 0; b < array.tuples; b += 37) {
    const std::uint64_t e = std::min(array.tuples, b + 37);
    array.fill(b, e, std::span<std::byte>(out.data() + b * tupleBytes, (e - b) * tupleBytes));
  }
  return out;
}

template <class T>
std::vector<std::byte> bytesOf(const T* data, std::size_t count) {
  std::vector<std::byte> out(count * sizeof(T));
  std::memcpy(out.data(), data, out.size());
  return out;
}

TEST(Generator, StreamingCallbacksEqualTheInMemoryMesh) {
  for (const char* flow : {"hill", "stokes-sphere", "wavy-vortex", "toy-cases"}) {
    SCOPED_TRACE(flow);
    GenerateOptions o;
    o.flow = flow;
    o.resolution = std::array<int, 3>{3, 3, 5};
    o.jitter = 0.12;
    o.seed = 42;
    o.gradient = true;
    const Dataset dataset(o);
    const mesh::HexMesh m = dataset.toMesh();
    const io::VtuGrid grid = dataset.describe();
    ASSERT_EQ(grid.points, m.nodeCount());
    ASSERT_EQ(grid.cells, m.cellCount());
    const auto points = produce({"Points", 3, grid.pointType, grid.points, grid.fillPoints});
    EXPECT_EQ(points, bytesOf(m.points.front().data(), 3 * m.nodeCount()));
    std::vector<std::int64_t> ids(8 * grid.cells);
    grid.fillConnectivity(0, grid.cells, ids);
    for (std::size_t c = 0; c < m.cellCount(); ++c)
      for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(ids[8 * c + k], static_cast<std::int64_t>(m.cells[c][k]));
    ASSERT_EQ(grid.pointData.size(), 2u);
    for (const io::VtuArray& a : grid.pointData) {
      const mesh::DataArray* held = m.pointData.find(a.name);
      ASSERT_NE(held, nullptr);
      EXPECT_EQ(produce(a), bytesOf(held->values.data(), held->values.size())) << a.name;
    }
  }
}

TEST(Generator, Float64KeepsDoubleCoordinates) {
  GenerateOptions o;
  o.flow = "abc";
  o.resolution = std::array<int, 3>{3, 3, 3};
  o.precision = ScalarType::Float64;
  const Dataset dataset(o);
  const io::VtuGrid grid = dataset.describe();
  EXPECT_EQ(grid.pointType, ScalarType::Float64);
  const auto bytes = produce({"Points", 3, grid.pointType, grid.points, grid.fillPoints});
  std::vector<double> xyz(bytes.size() / 8);
  std::memcpy(xyz.data(), bytes.data(), bytes.size());
  EXPECT_EQ(xyz[3], 2.0 * kPi / 3.0);  // node 1: x = 2π/3, exactly the double
  EXPECT_EQ(xyz[3 * 63 + 2], 2.0 * kPi);
}

TEST(Generator, WrittenFileReadsBackAsTheInMemoryMesh) {
  const test::TemporaryDirectory scratch("generator");
  const fs::path& dir = scratch.path();
  GenerateOptions o;
  o.flow = "burgers";
  o.resolution = std::array<int, 3>{6, 5, 4};
  o.jitter = 0.1;
  o.gradient = true;
  const mesh::HexMesh expected = generateMesh(o);
  for (const bool compress : {true, false}) {
    const fs::path path = dir / "burgers.vtu";
    generateVtu(o, path, {.compress = compress, .blockBytes = 1000});
    const mesh::HexMesh read = io::parseVtu(readWholeFile(path), path.string());
    ASSERT_EQ(read.nodeCount(), expected.nodeCount());
    EXPECT_EQ(std::memcmp(read.points.data(), expected.points.data(), 12 * expected.nodeCount()), 0);
    EXPECT_EQ(read.cells, expected.cells);
    for (const auto name : {kVelocityArray, kGradientArray}) {
      const mesh::DataArray* a = read.pointData.find(name);
      ASSERT_NE(a, nullptr);
      EXPECT_EQ(a->values, expected.pointData.find(name)->values);
    }
  }
  EXPECT_EQ(scratch.entryCount(), 1u);
}

}  // namespace
}  // namespace vrf::gen
