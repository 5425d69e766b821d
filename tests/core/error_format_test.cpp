// The one-line error format every reader and the CLI rely on: "<source>: <place>: <what>", the
// place left out when empty, and never a line break (scripts grep logs line by line). The
// expected strings are the format of include/vrf/core/error.h written out by hand.
#include "vrf/core/error.h"

#include <gtest/gtest.h>

namespace vrf {
namespace {

TEST(ErrorFormat, SourcePlaceAndWhatJoinedByColons) {
  EXPECT_EQ(formatInputError("mesh.vtk", "line 3", "bad value"), "mesh.vtk: line 3: bad value");
}

TEST(ErrorFormat, EmptyPlaceIsLeftOut) {
  EXPECT_EQ(formatInputError("frame.png", "", "cannot open"), "frame.png: cannot open");
}

TEST(ErrorFormat, LineBreaksBecomeSpaces) {
  EXPECT_EQ(formatInputError("a.vtu", "Piece 0", "two\nlines\r\nhere"), "a.vtu: Piece 0: two lines  here");
  EXPECT_EQ(formatInputError("multi\nline.vtk", "", "x"), "multi line.vtk: x");
}

TEST(ErrorFormat, ThrowInputErrorCarriesTheFormattedMessage) {
  try {
    throwInputError("scene.json", "camera.fov", "must be in (0, 180)\n");
    FAIL() << "no exception";
  } catch (const InputError& error) {
    EXPECT_STREQ(error.what(), "scene.json: camera.fov: must be in (0, 180) ");
  }
}

}  // namespace
}  // namespace vrf
