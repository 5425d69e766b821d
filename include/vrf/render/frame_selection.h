#pragma once
/// \file `--frames A:B[:S]` / `frames.select`: which frames of a sequence (timesteps, a time
/// series, an orbit) a run renders. Python slice semantics: frames A, A+S, ... up to but not
/// including B; A and B may be left out (the first frame, past the last) and count from the end
/// when negative; S is a positive step (default 1). "A" alone is the one frame A.

#include <optional>
#include <string_view>
#include <vector>

namespace vrf::render {

struct FrameSelection {
  std::optional<long long> start, stop;  ///< nullopt: from the first frame, through the last.
  long long step = 1;
  bool single = false;                   ///< "A": only frame A.
};

/// Parses "A:B[:S]" or "A". InputError "<source>: <place>: ..." for anything else, a step that
/// is not positive, or numbers past ±10^9.
FrameSelection parseFrameSelection(std::string_view text, std::string_view source, std::string_view place);

/// The frame indices `selection` picks out of `count` frames, increasing. InputError naming
/// `source` and `place` when it picks none (a range past the end, a single frame out of range).
std::vector<int> selectFrames(const FrameSelection& selection, int count, std::string_view source,
                              std::string_view place);

}  // namespace vrf::render
