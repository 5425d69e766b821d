// The one velocity rule (field/velocity_array.h): an explicit name wins (point data, else cell
// data), then each documented name in any case, point data before cell data, then the only
// 3-component array; two candidates and no candidate are errors that list them.
#include "vrf/field/velocity_array.h"

#include <gtest/gtest.h>

#include <string>

#include "vrf/core/error.h"

namespace vrf::field {
namespace {

mesh::DataArray array(const std::string& name, int components) {
  return {name, components, {}, ScalarType::Float32};
}

struct Arrays {
  mesh::FieldSet point, cell;
};

VelocityArray resolve(const Arrays& a, const std::string& explicitName = "") {
  return resolveVelocityArray(a.point, a.cell, explicitName, "m.vtu");
}

/// The InputError message of resolving, or "" when it resolves.
std::string errorOf(const Arrays& a, const std::string& explicitName = "") {
  try {
    (void)resolve(a, explicitName);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(VelocityArray, AnExplicitNameWinsOverTheListedNames) {
  Arrays a;
  a.point.add(array("velocity", 3));
  a.point.add(array("flow", 3));
  const VelocityArray v = resolve(a, "flow");
  EXPECT_EQ(v.name, "flow");
  EXPECT_EQ(v.association, Association::Point);
}

TEST(VelocityArray, AnExplicitNameFindsCellDataWhenNoPointArrayHasIt) {
  Arrays a;
  a.point.add(array("velocity", 3));
  a.cell.add(array("Ucell", 3));
  const VelocityArray v = resolve(a, "Ucell");
  EXPECT_EQ(v.name, "Ucell");
  EXPECT_EQ(v.association, Association::Cell);
  a.point.add(array("Ucell", 3));
  EXPECT_EQ(resolve(a, "Ucell").association, Association::Point) << "point data first";
}

TEST(VelocityArray, AnExplicitNameIsExactAndNeedsThreeComponents) {
  Arrays a;
  a.point.add(array("velocity", 3));
  a.point.add(array("p", 1));
  EXPECT_EQ(errorOf(a, "Velocity"),
            "m.vtu: velocity array: no point or cell array named 'Velocity'; the mesh has point 'velocity' (3 "
            "components), point 'p' (1 component)");
  EXPECT_EQ(errorOf(a, "p"), "m.vtu: velocity array: point array 'p' has 1 component; the velocity needs 3");
}

TEST(VelocityArray, EachListedNameInAnyCase) {
  for (const std::string name : {"velocity", "Velocity", "VELOCITY", "U", "u", "vel", "Vel", "VEL", "V", "v"}) {
    Arrays a;
    a.point.add(array("pressure", 1));
    a.point.add(array("vorticity", 3));
    a.point.add(array(name, 3));
    const VelocityArray v = resolve(a);
    EXPECT_EQ(v.name, name);
    EXPECT_EQ(v.association, Association::Point) << name;
  }
}

TEST(VelocityArray, TheListOrderDecidesBetweenListedNames) {
  Arrays a;
  a.point.add(array("V", 3));
  a.point.add(array("vel", 3));
  a.point.add(array("U", 3));
  EXPECT_EQ(resolve(a).name, "U");
  a.point.add(array("Velocity", 3));
  EXPECT_EQ(resolve(a).name, "Velocity");
}

TEST(VelocityArray, ListedNamesOnlyCountWithThreeComponents) {
  Arrays a;
  a.point.add(array("velocity", 1));  // a speed, say
  a.point.add(array("U", 3));
  EXPECT_EQ(resolve(a).name, "U");
}

TEST(VelocityArray, PointDataBeforeCellDataThenCellData) {
  Arrays a;
  a.cell.add(array("velocity", 3));
  a.point.add(array("vel", 3));
  EXPECT_EQ(resolve(a).name, "vel");
  EXPECT_EQ(resolve(a).association, Association::Point);
  Arrays cellsOnly;
  cellsOnly.point.add(array("p", 1));
  cellsOnly.cell.add(array("p", 1));
  cellsOnly.cell.add(array("U", 3));
  EXPECT_EQ(resolve(cellsOnly).name, "U");
  EXPECT_EQ(resolve(cellsOnly).association, Association::Cell);
}

TEST(VelocityArray, TwoArraysMatchingOneNameAreAmbiguous) {
  Arrays a;
  a.point.add(array("U", 3));
  a.point.add(array("u", 3));
  EXPECT_EQ(errorOf(a),
            "m.vtu: velocity array: ambiguous: point array 'U', point array 'u' all match the name 'U'; choose one "
            "with input.velocity_array (derive: --velocity)");
  EXPECT_EQ(resolve(a, "u").name, "u") << "an explicit name settles it";
}

TEST(VelocityArray, TheOnlyThreeComponentArrayIsTheFallback) {
  Arrays a;
  a.point.add(array("p", 1));
  a.point.add(array("flow", 3));
  a.point.add(array("stress", 9));
  EXPECT_EQ(resolve(a).name, "flow");
  Arrays cells;
  cells.point.add(array("p", 1));
  cells.cell.add(array("flux", 3));
  EXPECT_EQ(resolve(cells).name, "flux");
  EXPECT_EQ(resolve(cells).association, Association::Cell);
}

TEST(VelocityArray, SeveralUnnamedVectorsAreAmbiguousAndListed) {
  Arrays a;
  a.point.add(array("flow", 3));
  a.point.add(array("Normals", 3));
  EXPECT_EQ(errorOf(a),
            "m.vtu: velocity array: ambiguous: none is named velocity, U, vel or V, and there are 2 3-component point "
            "arrays (point array 'flow', point array 'Normals'); choose one with input.velocity_array (derive: "
            "--velocity)");
}

TEST(VelocityArray, NothingFoundListsWhatExists) {
  Arrays a;
  a.point.add(array("p", 1));
  a.cell.add(array("stress", 9));
  EXPECT_EQ(errorOf(a),
            "m.vtu: velocity array: no 3-component point or cell array to use as the velocity; the mesh has point "
            "'p' (1 component), cell 'stress' (9 components)");
  EXPECT_EQ(errorOf(Arrays{}),
            "m.vtu: velocity array: no 3-component point or cell array to use as the velocity; the mesh has no "
            "point or cell arrays");
}

TEST(VelocityArray, AnExplicitNameTheReaderSkippedSaysWhy) {
  mesh::HexMesh m;
  m.pointData.add(array("velocity", 3));
  m.skippedArrays.push_back({"flags", true, "Bit"});
  try {
    (void)resolveVelocityArray(m, "flags", "m.vtu");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "m.vtu: velocity array: the point array 'flags' of type Bit was skipped: vrf reads numeric arrays only");
  }
  EXPECT_EQ(resolveVelocityArray(m, "", "m.vtu").name, "velocity");
}

}  // namespace
}  // namespace vrf::field
