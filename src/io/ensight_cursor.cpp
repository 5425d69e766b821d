#include "ensight_cursor.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cstring>

#include "vrf/core/error.h"
#include "vrf/io/read_limits.h"

namespace vrf::io::ensight {
namespace {

constexpr std::size_t kRecordBytes = 80;

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

std::string_view trimmed(std::string_view text) {
  while (!text.empty() && isBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && isBlank(text.back())) text.remove_suffix(1);
  return text;
}

bool startsWithIgnoreCase(std::string_view text, std::string_view prefix) {
  if (text.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(text[i])) != std::tolower(static_cast<unsigned char>(prefix[i])))
      return false;
  return true;
}

std::uint32_t wordAt(std::string_view bytes, std::size_t pos, bool bigEndian) {
  std::uint32_t word = 0;
  std::memcpy(&word, bytes.data() + pos, sizeof word);
  const bool swap = bigEndian != (std::endian::native == std::endian::big);
  return swap ? __builtin_bswap32(word) : word;
}

/// A word that reads as 80 in either byte order: the length of a Fortran record's first string.
bool isFortranMarker(std::string_view bytes, std::size_t pos) {
  return bytes.size() >= pos + 4 && (wordAt(bytes, pos, false) == kRecordBytes || wordAt(bytes, pos, true) == kRecordBytes);
}

/// A short quote of what was found, for messages (non-printable bytes as '?').
std::string quote(std::string_view text) {
  std::string out(text.substr(0, 24));
  for (char& c : out)
    if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
  return "'" + out + (text.size() > 24 ? "...'" : "'");
}

}  // namespace

Cursor::Cursor(std::string_view bytes, std::string source, Encoding encoding)
    : bytes_(bytes), source_(std::move(source)), binary_(encoding == Encoding::Binary) {
  if (encoding != Encoding::Detect) return;
  if (startsWithIgnoreCase(bytes_, "C Binary")) {
    binary_ = true;
    if (bytes_.size() < kRecordBytes) fail("unexpected end of file in the 'C Binary' record");
    pos_ = kRecordBytes;
    return;
  }
  if (isFortranMarker(bytes_, 0) && (startsWithIgnoreCase(bytes_.substr(4), "Fortran Binary") ||
                                     (bytes_.size() >= 88 && isFortranMarker(bytes_, 84))))
  {
    binary_ = true;  // places in bytes
    fail("Fortran binary EnSight files are not supported; write the case as C Binary or ASCII");
  }
  binary_ = false;
}

std::string Cursor::place() const { return placeOf(pos_ == recordEnd_ ? recordStart_ : pos_); }

std::string Cursor::placeOf(std::size_t at) const {
  if (binary_) return "byte " + std::to_string(at);
  const auto end = bytes_.begin() + static_cast<std::ptrdiff_t>(std::min(at, bytes_.size()));
  return "line " + std::to_string(std::count(bytes_.begin(), end, '\n') + 1);
}

void Cursor::fail(std::string_view what) const { throwInputError(source_, place(), what); }

void Cursor::failHere(std::string_view what) const { throwInputError(source_, placeOf(pos_), what); }

std::string_view Cursor::asciiLine() {
  // After numbers the position is inside their line: the rest of it must be blank.
  if (pos_ > 0 && pos_ < bytes_.size() && bytes_[pos_ - 1] != '\n') {
    const std::size_t eol = bytes_.find('\n', pos_);
    const std::string_view rest = bytes_.substr(pos_, eol == std::string_view::npos ? std::string_view::npos : eol - pos_);
    if (!trimmed(rest).empty()) failHere("unexpected text " + quote(trimmed(rest)) + " after the numbers of the line");
    pos_ = eol == std::string_view::npos ? bytes_.size() : eol + 1;
  }
  const std::size_t eol = bytes_.find('\n', pos_);
  const std::size_t end = eol == std::string_view::npos ? bytes_.size() : eol;
  const std::string_view line = bytes_.substr(pos_, end - pos_);
  pos_ = eol == std::string_view::npos ? bytes_.size() : eol + 1;
  return line;
}

std::string Cursor::readDescription(std::string_view what) {
  if (binary_) {
    if (bytes_.size() - pos_ < kRecordBytes) failHere("unexpected end of file, expected the " + std::string(what));
    std::string_view record = bytes_.substr(pos_, kRecordBytes);
    record = record.substr(0, record.find('\0'));
    recordStart_ = pos_;
    pos_ += kRecordBytes;
    recordEnd_ = pos_;
    return std::string(trimmed(record));
  }
  if (pos_ >= bytes_.size()) failHere("unexpected end of file, expected the " + std::string(what));
  const std::string_view line = asciiLine();
  recordStart_ = static_cast<std::size_t>(line.data() - bytes_.data());
  recordEnd_ = pos_;
  return std::string(trimmed(line));
}

std::optional<std::string> Cursor::readKeyword() {
  if (binary_) {
    if (pos_ == bytes_.size()) return std::nullopt;
    return readDescription("next record");
  }
  while (pos_ < bytes_.size()) {
    const std::string_view line = asciiLine();
    if (!trimmed(line).empty()) {
      recordStart_ = static_cast<std::size_t>(line.data() - bytes_.data());
      recordEnd_ = pos_;
      return std::string(trimmed(line));
    }
  }
  return std::nullopt;
}

std::uint32_t Cursor::rawWord(std::string_view what) {
  if (bytes_.size() - pos_ < 4) failHere("unexpected end of file, expected " + std::string(what));
  const std::uint32_t word = wordAt(bytes_, pos_, bigEndian_);
  pos_ += 4;
  return word;
}

std::string_view Cursor::asciiNumber(std::string_view what) {
  while (pos_ < bytes_.size() && isBlank(bytes_[pos_])) ++pos_;
  if (pos_ >= bytes_.size()) failHere("unexpected end of file, expected " + std::string(what));
  return bytes_.substr(pos_);
}

std::int32_t Cursor::readPartNumber() {
  if (!binary_ || orderKnown_) {
    const std::int32_t number = readInt("the part number");
    if (number < 1) failHere("part number " + std::to_string(number) + " is not positive");
    return number;
  }
  if (bytes_.size() - pos_ < 4) failHere("unexpected end of file, expected the part number");
  const auto little = static_cast<std::int32_t>(wordAt(bytes_, pos_, false));
  const auto big = static_cast<std::int32_t>(wordAt(bytes_, pos_, true));
  // The part number is small, so only one byte order makes it plausible (VTK decides the same way).
  if (little >= 1 && little <= kMaxPartNumber) {
    bigEndian_ = false;
  } else if (big >= 1 && big <= kMaxPartNumber) {
    bigEndian_ = true;
  } else {
    failHere("part number " + std::to_string(little) + " (byte-swapped " + std::to_string(big) +
         ") is not in [1, " + std::to_string(kMaxPartNumber) + "] in either byte order: not an EnSight Gold C Binary part");
  }
  orderKnown_ = true;
  pos_ += 4;
  return bigEndian_ ? big : little;
}

std::int32_t Cursor::readInt(std::string_view what) {
  if (binary_) return static_cast<std::int32_t>(rawWord(what));
  const std::string_view text = asciiNumber(what);
  std::int64_t value = 0;
  const char* first = text.data();
  if (*first == '+') ++first;
  const auto [end, ec] = std::from_chars(first, text.data() + text.size(), value);
  const bool separated = end == text.data() + text.size() || isBlank(*end);
  if (ec != std::errc() || !separated || value < INT32_MIN || value > INT32_MAX) {
    const std::size_t length = std::min(text.find_first_of(" \t\r\n"), text.size());
    failHere("expected an integer (" + std::string(what) + "), got " + quote(text.substr(0, length)));
  }
  pos_ += static_cast<std::size_t>(end - text.data());
  return static_cast<std::int32_t>(value);
}

float Cursor::readFloat(std::string_view what) {
  if (binary_) return std::bit_cast<float>(rawWord(what));
  const std::string_view text = asciiNumber(what);
  float value = 0.0f;
  const char* first = text.data();
  if (*first == '+') ++first;
  auto [end, ec] = std::from_chars(first, text.data() + text.size(), value);
  // Out of float range: from_chars reports it and leaves the value; the number is read as ±inf
  // (or 0 when it underflows), which validation reports as non-finite like any other.
  if (ec == std::errc::result_out_of_range) {
    double wide = 0.0;
    std::from_chars(first, text.data() + text.size(), wide);
    value = static_cast<float>(wide);
    ec = std::errc();
  }
  // Fixed-width fields may touch: "1.00000e+00-2.00000e+00" is two numbers.
  const bool separated =
      end == text.data() + text.size() || isBlank(*end) || *end == '-' || *end == '+';
  if (ec != std::errc() || !separated) {
    const std::size_t length = std::min(text.find_first_of(" \t\r\n"), text.size());
    failHere("expected a number (" + std::string(what) + "), got " + quote(text.substr(0, length)));
  }
  pos_ += static_cast<std::size_t>(end - text.data());
  return value;
}

void Cursor::requireValues(std::uint64_t count, std::string_view what) const {
  const std::uint64_t left = bytes_.size() - pos_;
  // Binary values are 4 bytes; an ASCII value is at least one character and a separator.
  const std::uint64_t room = binary_ ? left / 4 : (left + 1) / 2;
  if (count > room)
    failHere(std::to_string(count) + " values of " + std::string(what) + " declared, but only " + std::to_string(left) +
         " bytes are left in the file");
}

std::uint64_t Cursor::readCount(std::string_view what, std::uint64_t valuesPerItem) {
  const std::int32_t count = readInt(what);
  if (count < 0) failHere("negative count " + std::to_string(count) + " of " + std::string(what));
  requireValues(saturatingProduct(static_cast<std::uint64_t>(count), valuesPerItem), what);
  return static_cast<std::uint64_t>(count);
}

void Cursor::skipValues(std::uint64_t count, std::string_view what) {
  requireValues(count, what);
  if (binary_) {
    pos_ += static_cast<std::size_t>(count) * 4;
    return;
  }
  for (std::uint64_t i = 0; i < count; ++i) (void)readFloat(what);
}

}  // namespace vrf::io::ensight
