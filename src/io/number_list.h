#pragma once
/// \file A fixed count of whitespace-separated numbers in an attribute (VTK's Extent,
/// WholeExtent, Origin, Spacing, Direction).

#include <charconv>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string_view>
#include <type_traits>
#include <vector>

namespace vrf::io {

/// Exactly `count` numbers of type T separated by spaces, tabs or line ends (floating values
/// finite); nullopt if the text holds anything else.
template <class T>
std::optional<std::vector<T>> parseNumberList(std::string_view text, std::size_t count) {
  std::vector<T> values;
  std::size_t position = 0;
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  while (true) {
    while (position < text.size() && space(text[position])) ++position;
    if (position == text.size()) break;
    std::size_t end = position;
    while (end < text.size() && !space(text[end])) ++end;
    T value{};
    const auto [stop, error] = std::from_chars(text.data() + position, text.data() + end, value);
    if (error != std::errc() || stop != text.data() + end || values.size() == count) return std::nullopt;
    if constexpr (std::is_floating_point_v<T>)
      if (!std::isfinite(value)) return std::nullopt;
    values.push_back(value);
    position = end;
  }
  if (values.size() != count) return std::nullopt;
  return values;
}

}  // namespace vrf::io
