// `--frames A:B[:S]` (render/frame_selection.h): Python slice semantics. The expected lists are
// what Python 3 gives for list(range(5))[A:B:S].
#include "vrf/render/frame_selection.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "vrf/core/error.h"

namespace vrf::render {
namespace {

std::vector<int> select(const std::string& text, int count) {
  return selectFrames(parseFrameSelection(text, "test", "frames.select"), count, "test", "frames.select");
}

std::string errorOf(const std::string& text, int count) {
  try {
    select(text, count);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

TEST(FrameSelection, FollowsPythonSlices) {
  using V = std::vector<int>;
  EXPECT_EQ(select("0:3", 5), (V{0, 1, 2}));
  EXPECT_EQ(select("1:", 5), (V{1, 2, 3, 4}));
  EXPECT_EQ(select("::2", 5), (V{0, 2, 4}));
  EXPECT_EQ(select("-2:", 5), (V{3, 4}));
  EXPECT_EQ(select("1:4:2", 5), (V{1, 3}));
  EXPECT_EQ(select(":-1", 5), (V{0, 1, 2, 3}));
  EXPECT_EQ(select("-10:2", 5), (V{0, 1}));
  EXPECT_EQ(select("3:100", 5), (V{3, 4}));
  EXPECT_EQ(select("1:5:3", 5), (V{1, 4}));
  EXPECT_EQ(select(":", 5), (V{0, 1, 2, 3, 4}));
  EXPECT_EQ(select("+1:+3", 5), (V{1, 2}));
  // One index: that frame alone, negative from the end.
  EXPECT_EQ(select("2", 5), (V{2}));
  EXPECT_EQ(select("-1", 5), (V{4}));
  // No selection: every frame.
  EXPECT_EQ(selectFrames(FrameSelection{}, 3, "test", "frames.select"), (V{0, 1, 2}));
}

TEST(FrameSelection, RefusesWhatSelectsNothingOrIsNotARange) {
  EXPECT_EQ(errorOf("5:9", 3), "test: frames.select: selects no frame of the sequence's 3 (frames 0 to 2; B is exclusive)");
  EXPECT_EQ(errorOf("2:2", 3), "test: frames.select: selects no frame of the sequence's 3 (frames 0 to 2; B is exclusive)");
  EXPECT_EQ(errorOf("3", 3), "test: frames.select: frame 3 is out of range: the sequence has 3 frame(s), 0 to 2");
  EXPECT_EQ(errorOf("-4", 3), "test: frames.select: frame -4 is out of range: the sequence has 3 frame(s), 0 to 2");
  EXPECT_EQ(errorOf("1:2:0", 3), "test: frames.select: the step of '1:2:0' must be positive (frames render in order)");
  EXPECT_EQ(errorOf("3:0:-1", 3), "test: frames.select: the step of '3:0:-1' must be positive (frames render in order)");
  EXPECT_EQ(errorOf("1:2:3:4", 9), "test: frames.select: '1:2:3:4' has more than two ':' (a frame range is A:B[:S])");
  EXPECT_EQ(errorOf("a:b", 3), "test: frames.select: 'a:b' is not a frame range A:B[:S] (integers, B exclusive, e.g. 0:10:2)");
  EXPECT_EQ(errorOf("1.5:", 3), "test: frames.select: '1.5:' is not a frame range A:B[:S] (integers, B exclusive, e.g. 0:10:2)");
  EXPECT_EQ(errorOf("99999999999:", 3),
            "test: frames.select: '99999999999:' is not a frame range A:B[:S] (integers, B exclusive, e.g. 0:10:2)");
  EXPECT_EQ(errorOf("", 3), "test: frames.select: is empty; give a frame range A:B[:S] or a frame A");
  EXPECT_EQ(errorOf("+:", 3), "test: frames.select: '+:' is not a frame range A:B[:S] (integers, B exclusive, e.g. 0:10:2)");
}

}  // namespace
}  // namespace vrf::render
