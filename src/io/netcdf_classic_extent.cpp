#include "netcdf_classic_extent.h"

#include <algorithm>
#include <limits>
#include <vector>

namespace vrf::io {
namespace {

constexpr std::uint32_t kDimensionTag = 0x0A;
constexpr std::uint32_t kVariableTag = 0x0B;
constexpr std::uint32_t kAttributeTag = 0x0C;
constexpr std::uint64_t kStreamingRecords = 0xFFFFFFFFu;

/// Big-endian cursor over the header; any read past the end sets `failed` and returns 0.
struct Cursor {
  std::string_view bytes;
  std::size_t at = 0;
  bool failed = false;
  bool wide = false;  // CDF-5: counts and lengths are 64-bit

  std::uint64_t read(std::size_t size) {
    if (failed || bytes.size() - at < size) {
      failed = true;
      return 0;
    }
    std::uint64_t value = 0;
    for (std::size_t i = 0; i < size; ++i) value = (value << 8) | static_cast<unsigned char>(bytes[at + i]);
    at += size;
    return value;
  }
  std::uint64_t count() { return read(wide ? 8 : 4); }
  void skip(std::uint64_t size) {
    const std::uint64_t padded = size + ((4 - size % 4) % 4);
    if (failed || padded < size || bytes.size() - at < padded) {
      failed = true;
      return;
    }
    at += static_cast<std::size_t>(padded);
  }
  void skipName() { skip(count()); }
};

std::uint64_t typeSize(std::uint64_t type) {
  switch (type) {
    case 1: case 2: case 7: return 1;   // byte, char, ubyte
    case 3: case 8: return 2;           // short, ushort
    case 4: case 5: case 9: return 4;   // int, float, uint
    case 6: case 10: case 11: return 8; // double, int64, uint64
    default: return 0;
  }
}

std::uint64_t saturatingMul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}

std::uint64_t saturatingAdd(std::uint64_t a, std::uint64_t b) {
  return b > std::numeric_limits<std::uint64_t>::max() - a ? std::numeric_limits<std::uint64_t>::max() : a + b;
}

void skipAttributes(Cursor& c) {
  const std::uint64_t tag = c.read(4);
  const std::uint64_t n = c.count();
  if (tag == 0 && n == 0) return;
  if (tag != kAttributeTag) {
    c.failed = true;
    return;
  }
  for (std::uint64_t i = 0; i < n && !c.failed; ++i) {
    c.skipName();
    const std::uint64_t size = typeSize(c.read(4));
    const std::uint64_t values = c.count();
    if (size == 0) c.failed = true;
    c.skip(saturatingMul(size, values));
  }
}

}  // namespace

std::optional<NetcdfClassicExtent> netcdfClassicExtent(std::string_view head) {
  if (head.size() < 4 || head.substr(0, 3) != "CDF" || (head[3] != 1 && head[3] != 2 && head[3] != 5)) return std::nullopt;
  Cursor c{head, 4};
  c.wide = head[3] == 5;
  const bool wideOffsets = head[3] != 1;
  NetcdfClassicExtent extent;
  const std::uint64_t records = c.count();

  std::vector<std::uint64_t> dimensions;
  {
    const std::uint64_t tag = c.read(4);
    const std::uint64_t n = c.count();
    if (!(tag == 0 && n == 0)) {
      if (tag != kDimensionTag) return extent;
      for (std::uint64_t i = 0; i < n && !c.failed; ++i) {
        c.skipName();
        dimensions.push_back(c.count());  // 0: the record dimension
      }
    }
  }
  skipAttributes(c);

  struct Variable {
    std::uint64_t begin, bytes;
    bool record;
  };
  std::vector<Variable> variables;
  {
    const std::uint64_t tag = c.read(4);
    const std::uint64_t n = c.count();
    if (!(tag == 0 && n == 0)) {
      if (tag != kVariableTag) return extent;
      for (std::uint64_t i = 0; i < n && !c.failed; ++i) {
        c.skipName();
        const std::uint64_t rank = c.count();
        std::uint64_t elements = 1;
        bool record = false;
        for (std::uint64_t d = 0; d < rank && !c.failed; ++d) {
          const std::uint64_t id = c.count();
          if (id >= dimensions.size()) {
            c.failed = true;
            break;
          }
          if (d == 0 && dimensions[id] == 0) record = true;
          else elements = saturatingMul(elements, dimensions[id]);
        }
        skipAttributes(c);
        const std::uint64_t size = typeSize(c.read(4));
        c.count();  // vsize: padded, and clamped for large variables; recomputed above instead
        const std::uint64_t begin = c.read(wideOffsets ? 8 : 4);
        if (size == 0) c.failed = true;
        variables.push_back({begin, saturatingMul(elements, size), record});
      }
    }
  }
  if (c.failed) return extent;

  std::uint64_t recordSize = 0;
  std::size_t recordVariables = 0;
  for (const Variable& v : variables)
    if (v.record) {
      recordSize = saturatingAdd(recordSize, v.bytes + ((4 - v.bytes % 4) % 4));
      ++recordVariables;
    }
  if (recordVariables == 1)  // a lone record variable is stored without padding between records
    for (const Variable& v : variables)
      if (v.record) recordSize = v.bytes;
  const std::uint64_t usedRecords = records == kStreamingRecords ? 0 : records;
  std::uint64_t end = c.at;
  for (const Variable& v : variables) {
    std::uint64_t last = v.bytes;
    if (v.record) last = usedRecords == 0 ? 0 : saturatingAdd(saturatingMul(usedRecords - 1, recordSize), v.bytes);
    end = std::max(end, saturatingAdd(v.begin, last));
  }
  extent.dataEnd = end;
  extent.headerComplete = true;
  return extent;
}

}  // namespace vrf::io
