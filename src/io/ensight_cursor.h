#pragma once
/// \file Internal to the EnSight Gold reader: a read position in the bytes of one geometry or
/// variable file, in either of the two encodings vrf reads. C Binary files are 80-byte string
/// records, 4-byte integers and 4-byte floats in one byte order (found from the first part
/// number, as VTK does); ASCII files are lines, with numbers in free format (fixed-width fields
/// that touch, "-1.00000e+00-2.00000e+00", are read as two numbers). Places in errors are
/// "byte N" (binary) or "line N" (ASCII).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace vrf::io::ensight {

class Cursor {
 public:
  enum class Encoding { Detect, Binary, Ascii };

  /// `Detect` (a geometry file) reads the encoding from the first record: "C Binary" is binary
  /// and is consumed, a Fortran record marker is refused (InputError naming the encoding),
  /// anything else is ASCII. Variable files have no such record: they are read in the encoding
  /// of their geometry file.
  Cursor(std::string_view bytes, std::string source, Encoding encoding);

  bool binary() const { return binary_; }
  const std::string& source() const { return source_; }

  /// A description record taken as it is (binary: 80 bytes up to the first NUL; ASCII: the next
  /// line, which may be empty), trailing blanks removed.
  std::string readDescription(std::string_view what);
  /// The next keyword record ("part", "coordinates", "hexa8", ...), trailing blanks removed;
  /// ASCII skips blank lines. nullopt at the end of the file.
  std::optional<std::string> readKeyword();

  /// A part number: the first one read fixes the byte order of a binary file (the one under which
  /// it lies in [1, kMaxPartNumber]); InputError when neither order gives such a number.
  std::int32_t readPartNumber();
  std::int32_t readInt(std::string_view what);
  /// A non-negative count, checked to leave room in the file for `count * valuesPerItem` values
  /// (4 bytes each in binary, at least 2 characters in ASCII) before anything is allocated.
  std::uint64_t readCount(std::string_view what, std::uint64_t valuesPerItem);
  float readFloat(std::string_view what);
  /// Skips `count` integers or floats (binary: 4 bytes each; ASCII: parsed and dropped).
  void skipValues(std::uint64_t count, std::string_view what);
  /// InputError unless `count` more values can lie in what is left of the file.
  void requireValues(std::uint64_t count, std::string_view what) const;

  /// "byte N" or "line N" of the read position, or of the record just read.
  std::string place() const;
  /// InputError at place() (an error about the record just read, or about the read position).
  [[noreturn]] void fail(std::string_view what) const;

  /// Largest part number taken as plausible when the byte order is found.
  static constexpr std::int32_t kMaxPartNumber = 65536;

 private:
  std::string placeOf(std::size_t at) const;
  /// InputError at the read position (a value that is missing or malformed).
  [[noreturn]] void failHere(std::string_view what) const;
  std::uint32_t rawWord(std::string_view what);
  std::string_view asciiLine();
  std::string_view asciiNumber(std::string_view what);

  std::string_view bytes_;
  std::string source_;
  std::size_t pos_ = 0;
  /// The last string record read, [start, end): named in errors raised right after it.
  std::size_t recordStart_ = 0;
  std::size_t recordEnd_ = std::string_view::npos;
  bool binary_ = false;
  bool orderKnown_ = false;
  bool bigEndian_ = false;
};

}  // namespace vrf::io::ensight
