#include "vrf/io/mesh_counts.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/pvtu_reader.h"

namespace vrf::io {
namespace {

/// Up to kPeekHeadBytes of a regular file; nullopt for anything else (a FIFO is not opened).
std::optional<std::string> readHead(const std::filesystem::path& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string head(kPeekHeadBytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

std::optional<std::uint64_t> parseCount(std::string_view text) {
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end == text.data()) return std::nullopt;
  return value;
}

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t begin = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > begin) out.push_back(line.substr(begin, i - begin));
  }
  return out;
}

MeshCounts peekLegacy(std::string_view head) {
  MeshCounts counts;
  bool binary = false;
  std::size_t pos = 0;
  int lineNumber = 0;
  while (pos < head.size()) {
    const std::size_t end = head.find('\n', pos);
    if (end == std::string_view::npos) break;  // a line cut by the head's end is not trusted
    const std::string_view line = head.substr(pos, end - pos);
    pos = end + 1;
    ++lineNumber;
    if (lineNumber <= 2) continue;  // "# vtk DataFile Version", then the title (free text)
    const std::vector<std::string_view> w = words(line);
    if (w.empty()) continue;
    if (lineNumber == 3) binary = equalsIgnoreCase(w[0], "BINARY");
    if (w.size() >= 2 && equalsIgnoreCase(w[0], "POINTS") && !counts.nodes) {
      counts.nodes = parseCount(w[1]);
      if (binary) break;  // the point values follow as bytes: lines end here
    } else if (w.size() >= 2 && equalsIgnoreCase(w[0], "CELLS") && !counts.cells) {
      // Legacy 5.x writes "CELLS offsets connectivity": the offsets count is cells + 1.
      const std::optional<std::uint64_t> first = parseCount(w[1]);
      const bool offsets = w.size() >= 3 && head.substr(pos, 7).starts_with("OFFSETS");
      counts.cells = (first && offsets && *first > 0) ? std::optional<std::uint64_t>(*first - 1) : first;
      break;
    }
  }
  return counts;
}

/// The value of attribute `name` in the tag text `tag` ("<Piece NumberOfPoints=\"8\" ...").
std::optional<std::uint64_t> attribute(std::string_view tag, std::string_view name) {
  std::size_t at = 0;
  while ((at = tag.find(name, at)) != std::string_view::npos) {
    const bool wordStart = at > 0 && std::isspace(static_cast<unsigned char>(tag[at - 1]));
    std::size_t i = at + name.size();
    at = i;
    if (!wordStart) continue;
    while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i]))) ++i;
    if (i >= tag.size() || tag[i] != '=') continue;
    ++i;
    while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i]))) ++i;
    if (i >= tag.size() || (tag[i] != '"' && tag[i] != '\'')) continue;
    const char quote = tag[i++];
    const std::size_t close = tag.find(quote, i);
    if (close == std::string_view::npos) return std::nullopt;
    return parseCount(tag.substr(i, close - i));
  }
  return std::nullopt;
}

MeshCounts peekVtu(std::string_view head) {
  MeshCounts counts;
  std::size_t at = 0;
  while ((at = head.find("<Piece", at)) != std::string_view::npos) {
    at += 6;
    if (at < head.size() && !std::isspace(static_cast<unsigned char>(head[at]))) continue;
    const std::size_t close = head.find('>', at);
    if (close == std::string_view::npos) return counts;
    const std::string_view tag = head.substr(at - 1, close - at + 1);
    counts.nodes = attribute(tag, "NumberOfPoints");
    counts.cells = attribute(tag, "NumberOfCells");
    return counts;
  }
  return counts;
}

std::optional<std::uint64_t> sum(std::optional<std::uint64_t> a, std::optional<std::uint64_t> b) {
  if (!a || !b || *b > UINT64_MAX - *a) return std::nullopt;
  return *a + *b;
}

}  // namespace

MeshCounts peekMeshCounts(const std::filesystem::path& path) {
  const std::string ext = lowerExtension(path);
  if (isPartitionedMeshPath(path)) {
    try {
      std::error_code error;
      if (!std::filesystem::is_regular_file(path, error)) return {};
      const std::vector<std::filesystem::path> pieces = parsePvtuPieceList(readWholeFile(path), path);
      MeshCounts total{std::uint64_t{0}, std::uint64_t{0}};
      for (const std::filesystem::path& piece : pieces) {
        const MeshCounts counts = peekMeshCounts(piece);
        total.nodes = sum(total.nodes, counts.nodes);
        total.cells = sum(total.cells, counts.cells);
      }
      return total;
    } catch (const InputError&) {
      return {};
    }
  }
  const std::optional<std::string> head = readHead(path);
  if (!head) return {};
  if (ext == ".vtu") return peekVtu(*head);
  if (ext == ".vtk") return peekLegacy(*head);
  return {};
}

}  // namespace vrf::io
