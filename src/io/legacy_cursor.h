#pragma once
/// \file Internal to the VTK legacy reader: a read position in the file's bytes that yields
/// whitespace-separated tokens, whole lines and big-endian binary blocks, and that names places in
/// errors ("line N" for text, "byte N" for binary data).

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/core/scalar_type.h"
#include "vrf/io/mapped_file.h"
#include "vrf/io/read_limits.h"

namespace vrf::io::legacy {

/// The N-byte big-endian unsigned integer at `p` (BINARY legacy data is big-endian).
template <std::size_t N>
inline std::uint64_t loadBigEndian(const unsigned char* p) {
  static_assert(N == 1 || N == 2 || N == 4 || N == 8);
  if constexpr (N == 1) {
    return p[0];
  } else if constexpr (std::endian::native == std::endian::little) {
    // One load and a byte swap instead of N shifts: this runs for every value of a block.
    if constexpr (N == 2) {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return __builtin_bswap16(v);
    } else if constexpr (N == 4) {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return __builtin_bswap32(v);
    } else {
      std::uint64_t v;
      std::memcpy(&v, p, 8);
      return __builtin_bswap64(v);
    }
  } else {
    std::uint64_t value = 0;
    for (std::size_t i = 0; i < N; ++i) value = (value << 8) | p[i];
    return value;
  }
}

/// How a legacy type name is stored: the element type and its width in a BINARY file.
struct LegacyType {
  ScalarType type = ScalarType::Float32;
  std::size_t binarySize = 4;  ///< Bytes per value in BINARY files (vtkIdType is written as 4).
  bool bit = false;            ///< "bit": one bit per value in BINARY files, most significant first.
};

/// Parses a legacy type name case-insensitively ("float", "vtktypeint64", "vtkIdType", ...).
std::optional<LegacyType> parseLegacyType(std::string_view name);

/// ASCII case-insensitive equality (VTK lowercases keywords before comparing them).
bool equalsIgnoreCase(std::string_view a, std::string_view b);

/// Decodes VTK's "%XX" escapes in names (the writer encodes spaces and other bytes that way).
std::string decodeName(std::string_view encoded);

/// Reads tokens, lines and data blocks from the bytes of one legacy file.
class Cursor {
 public:
  /// `mapping`, when given, is the MappedFile `bytes` views: decoded blocks hand its pages back.
  Cursor(std::string_view bytes, std::string_view source, bool binary = false, const MappedFile* mapping = nullptr);

  /// Switches data blocks between ASCII tokens and big-endian bytes (set from the header).
  void setBinary(bool binary) { binary_ = binary; }
  /// True once the header said BINARY.
  bool binary() const { return binary_; }
  /// Byte offset of the read position.
  std::size_t position() const { return pos_; }
  /// Bytes between the read position and the end of the input.
  std::size_t remaining() const { return bytes_.size() - pos_; }

  /// The rest of the current line without its "\n" or "\r\n"; consumes the newline.
  /// nullopt at the end of the input.
  std::optional<std::string_view> readLine();
  /// The next whitespace-separated token, or nullopt at the end of the input.
  std::optional<std::string_view> nextToken();
  /// The next token; throws "unexpected end of file, expected <expected>" if there is none.
  std::string_view requireToken(std::string_view expected);
  /// The next token if it lies on the current line (before the next newline), else nullopt.
  std::optional<std::string_view> tokenOnLine();
  /// True if the next token equals `keyword` (case-insensitive); consumes nothing.
  bool peekKeyword(std::string_view keyword) const;
  /// True if only whitespace is left.
  bool atEnd() const;

  /// Reads a non-negative decimal count; `what` names it in errors.
  std::uint64_t readCount(std::string_view what);
  /// Reads a decimal integer in [minValue, maxValue].
  std::int64_t readInteger(std::string_view what, std::int64_t minValue, std::int64_t maxValue);
  /// Parses `token` (the last token read) as a decimal integer in [minValue, maxValue].
  std::int64_t parseInteger(std::string_view token, std::string_view what, std::int64_t minValue,
                            std::int64_t maxValue) const;

  /// Reads `count` values of `type` (ASCII tokens or, in BINARY files, the bytes that start after
  /// the current line) converted to T (float, double or std::int64_t). Checks the count against
  /// the bytes left before allocating anything. `what` names the block in errors.
  template <class T>
  std::vector<T> readValues(const LegacyType& type, std::uint64_t count, std::string_view what);
  /// The same into the reader's own array: after the size checks and the charge, `allocate(count)`
  /// returns where the `count` values go (a span of exactly that size), so a reader decodes
  /// straight into its final array, without a second copy of the block.
  template <class T>
  void readValuesInto(const LegacyType& type, std::uint64_t count,
                      const std::function<std::span<T>(std::size_t)>& allocate, std::string_view what);

  /// BINARY files: the bytes of a block of `count` values of `type` (not "bit") that starts after
  /// the current line, checked against what is left (the same errors as readValues); the read
  /// position moves past them and nothing is charged. For a reader's fast path that decodes the
  /// block itself.
  std::string_view readBinaryBlock(const LegacyType& type, std::uint64_t count, std::string_view what);
  /// Moves the read position back to `pos`, a value position() returned: a fast path that
  /// found data outside its assumptions lets the general path read them again.
  void rewind(std::size_t pos) { pos_ = pos; }
  /// Hands the pages of a decoded block (a view into the bytes) back to the mapping, if any.
  void release(std::string_view block) const;

  /// Skips `count` string values (one line each in ASCII, length-prefixed in BINARY).
  void skipStrings(std::uint64_t count, std::string_view what);

  /// "line N" of byte offset `pos` (counting every newline before it, as an editor does).
  std::string linePlace(std::size_t pos) const;
  /// Throws InputError at the line of the last token read.
  [[noreturn]] void fail(std::string_view what) const;
  /// Throws InputError at the line holding byte offset `pos`.
  [[noreturn]] void failAtLine(std::size_t pos, std::string_view what) const;
  /// Throws InputError at "byte `pos`" (for errors inside binary data).
  [[noreturn]] void failAtByte(std::size_t pos, std::string_view what) const;

  /// Charges every block readValues decodes to `memory` (after the cheap size checks, before
  /// allocating); nullptr charges nothing. The estimate must outlive the cursor's reads.
  void setMemoryEstimate(MemoryEstimate* memory) { memory_ = memory; }
  /// Charges `bytes` for `what` to that estimate (InputError at the line of byte `placePos`
  /// once it passes the budget); nothing without an estimate.
  void charge(std::uint64_t bytes, std::size_t placePos, std::string_view what) const;

  /// Byte offset where the last token started (for messages about it).
  std::size_t lastTokenStart() const { return tokenStart_; }

 private:
  void skipWhitespace();
  /// BINARY files: data starts after the newline that ends the header line; only whitespace
  /// may stand between the header's last token and that newline.
  void enterBinaryBlock(std::string_view what);
  /// Checks that `count` values of `bytesPerValue` (binary) fit in what is left.
  void checkBinarySize(std::uint64_t count, std::size_t bytesPerValue, std::string_view what) const;
  void checkAsciiSize(std::uint64_t count, std::string_view what) const;
  template <class T>
  T parseAsciiValue(const LegacyType& type, std::uint64_t index, std::uint64_t count, std::string_view what);
  /// Decodes out.size() big-endian values of `type` at the read position, in parallel chunks.
  template <class T>
  void decodeBinary(const LegacyType& type, std::span<T> out) const;
  /// decodeBinary (or the bit unpacking) of a checked block, then the read position past it.
  template <class T>
  void decodeBinaryBlock(const LegacyType& type, std::span<T> out);

  std::string_view bytes_;
  std::string source_;
  bool binary_ = false;
  std::size_t pos_ = 0;
  std::size_t tokenStart_ = 0;
  MemoryEstimate* memory_ = nullptr;
  const MappedFile* mapping_ = nullptr;
};

}  // namespace vrf::io::legacy
