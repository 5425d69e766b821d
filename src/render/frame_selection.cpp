#include "vrf/render/frame_selection.h"

#include <algorithm>
#include <charconv>
#include <string>

#include "vrf/core/error.h"

namespace vrf::render {
namespace {

constexpr long long kLargestIndex = 1'000'000'000;

/// One slice bound: empty for "left out", else a whole decimal integer.
std::optional<long long> parseBound(std::string_view text, std::string_view source, std::string_view place,
                                    std::string_view whole) {
  if (text.empty()) return std::nullopt;
  long long value = 0;
  const char* begin = text.data();
  if (text.front() == '+') ++begin;  // from_chars takes '-' but not '+'
  const auto [end, error] = std::from_chars(begin, text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || begin == end || value > kLargestIndex ||
      value < -kLargestIndex)
    throwInputError(source, place,
                    "'" + std::string(whole) + "' is not a frame range A:B[:S] (integers, B exclusive, e.g. 0:10:2)");
  return value;
}

}  // namespace

FrameSelection parseFrameSelection(std::string_view text, std::string_view source, std::string_view place) {
  FrameSelection selection;
  const std::size_t first = text.find(':');
  if (first == std::string_view::npos) {
    selection.start = parseBound(text, source, place, text);
    if (!selection.start) throwInputError(source, place, "is empty; give a frame range A:B[:S] or a frame A");
    selection.single = true;
    return selection;
  }
  const std::size_t second = text.find(':', first + 1);
  selection.start = parseBound(text.substr(0, first), source, place, text);
  if (second == std::string_view::npos) {
    selection.stop = parseBound(text.substr(first + 1), source, place, text);
    return selection;
  }
  selection.stop = parseBound(text.substr(first + 1, second - first - 1), source, place, text);
  if (text.find(':', second + 1) != std::string_view::npos)
    throwInputError(source, place, "'" + std::string(text) + "' has more than two ':' (a frame range is A:B[:S])");
  if (const std::optional<long long> step = parseBound(text.substr(second + 1), source, place, text)) {
    if (*step <= 0)
      throwInputError(source, place, "the step of '" + std::string(text) + "' must be positive (frames render in order)");
    selection.step = *step;
  }
  return selection;
}

std::vector<int> selectFrames(const FrameSelection& selection, int count, std::string_view source,
                              std::string_view place) {
  const long long n = count;
  // A negative bound counts from the end; then, as in Python, bounds are clamped to [0, n].
  const auto clamp = [n](long long index) { return std::clamp(index < 0 ? index + n : index, 0LL, n); };
  std::vector<int> frames;
  if (selection.single) {
    const long long index = *selection.start < 0 ? *selection.start + n : *selection.start;
    if (index < 0 || index >= n)
      throwInputError(source, place,
                      "frame " + std::to_string(*selection.start) + " is out of range: the sequence has " +
                          std::to_string(count) + " frame(s), 0 to " + std::to_string(count - 1));
    frames.push_back(static_cast<int>(index));
    return frames;
  }
  const long long start = selection.start ? clamp(*selection.start) : 0;
  const long long stop = selection.stop ? clamp(*selection.stop) : n;
  for (long long i = start; i < stop; i += selection.step) frames.push_back(static_cast<int>(i));
  if (frames.empty())
    throwInputError(source, place,
                    "selects no frame of the sequence's " + std::to_string(count) +
                        " (frames 0 to " + std::to_string(count - 1) + "; B is exclusive)");
  return frames;
}

}  // namespace vrf::render
