#include "legacy_cursor.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstdlib>
#include <type_traits>
#include <utility>

#include "vrf/core/error.h"
#include "vrf/core/huge_pages.h"
#include "vrf/core/parallel.h"

namespace vrf::io::legacy {
namespace {

/// Values per chunk of a parallel binary decode: large enough that a chunk's work dwarfs its
/// scheduling, small enough that a 10^7-value block spreads over every thread.
constexpr std::size_t kDecodeGrain = std::size_t{1} << 16;

constexpr bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

constexpr char toLower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

int hexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  const char lower = toLower(c);
  if (lower >= 'a' && lower <= 'f') return lower - 'a' + 10;
  return -1;
}

/// A token as it may appear in a message: short, printable, on one line.
std::string quoted(std::string_view token) {
  constexpr std::size_t kMaxShown = 40;
  std::string shown;
  for (char c : token.substr(0, kMaxShown)) shown += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (token.size() > kMaxShown) shown += "...";
  return "'" + shown + "'";
}


/// Converts one decoded value to the requested element type.
template <class T, class V>
T convertValue(V value) {
  if constexpr (std::is_integral_v<T> && std::is_floating_point_v<V>) {
    // Callers reject floating types for integer destinations before reading.
    throw InternalError("legacy reader: floating value read into an integer array");
  } else {
    return static_cast<T>(value);
  }
}

/// Parses a floating token that from_chars found out of range (tiny or huge): strtod rounds
/// to zero, a denormal or infinity as VTK's stream reading would, and validation flags infinity.
double parseOutOfRange(std::string_view token) {
  const std::string copy(token);
  return std::strtod(copy.c_str(), nullptr);
}

}  // namespace

std::optional<LegacyType> parseLegacyType(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), toLower);
  if (lower == "vtkidtype" || lower == "idtype") return LegacyType{ScalarType::Int32, 4, false};
  if (lower == "bit") return LegacyType{ScalarType::UInt8, 1, true};
  const std::optional<ScalarType> type = parseLegacyScalarType(lower);
  if (!type) return std::nullopt;
  return LegacyType{*type, scalarSize(*type), false};
}

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (toLower(a[i]) != toLower(b[i])) return false;
  return true;
}

std::string decodeName(std::string_view encoded) {
  std::string decoded;
  decoded.reserve(encoded.size());
  for (std::size_t i = 0; i < encoded.size(); ++i) {
    if (encoded[i] == '%' && i + 2 < encoded.size()) {
      const int high = hexDigit(encoded[i + 1]);
      const int low = hexDigit(encoded[i + 2]);
      if (high >= 0 && low >= 0) {
        decoded += static_cast<char>(high * 16 + low);
        i += 2;
        continue;
      }
    }
    decoded += encoded[i];
  }
  return decoded;
}

Cursor::Cursor(std::string_view bytes, std::string_view source, bool binary, const MappedFile* mapping)
    : bytes_(bytes), source_(source), binary_(binary), mapping_(mapping) {}

void Cursor::charge(std::uint64_t bytes, std::size_t placePos, std::string_view what) const {
  if (!memory_) return;
  // The place is a line count from the file's start: linear in the offset, and it touches
  // every page before it (pages a mapped load has handed back), so only a message computes it.
  const bool fits = memory_->bytes() <= memory_->budget() && bytes <= memory_->budget() - memory_->bytes();
  memory_->add(bytes, fits ? std::string() : linePlace(placePos), what);
}

void Cursor::release(std::string_view block) const {
  if (mapping_ && !block.empty()) mapping_->release(block);
}

void Cursor::skipWhitespace() {
  while (pos_ < bytes_.size() && isSpace(bytes_[pos_])) ++pos_;
}

bool Cursor::atEnd() const {
  std::size_t p = pos_;
  while (p < bytes_.size() && isSpace(bytes_[p])) ++p;
  return p >= bytes_.size();
}

std::optional<std::string_view> Cursor::readLine() {
  if (pos_ >= bytes_.size()) return std::nullopt;
  tokenStart_ = pos_;
  const std::size_t newline = bytes_.find('\n', pos_);
  const std::size_t end = newline == std::string_view::npos ? bytes_.size() : newline;
  std::string_view line = bytes_.substr(pos_, end - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = newline == std::string_view::npos ? bytes_.size() : newline + 1;
  return line;
}

std::optional<std::string_view> Cursor::nextToken() {
  skipWhitespace();
  if (pos_ >= bytes_.size()) return std::nullopt;
  tokenStart_ = pos_;
  while (pos_ < bytes_.size() && !isSpace(bytes_[pos_])) ++pos_;
  return bytes_.substr(tokenStart_, pos_ - tokenStart_);
}

std::string_view Cursor::requireToken(std::string_view expected) {
  const std::optional<std::string_view> token = nextToken();
  if (!token) failAtLine(bytes_.size(), "unexpected end of file, expected " + std::string(expected));
  return *token;
}

std::optional<std::string_view> Cursor::tokenOnLine() {
  while (pos_ < bytes_.size() && bytes_[pos_] != '\n' && isSpace(bytes_[pos_])) ++pos_;
  if (pos_ >= bytes_.size() || bytes_[pos_] == '\n') return std::nullopt;
  return nextToken();
}

bool Cursor::peekKeyword(std::string_view keyword) const {
  std::size_t p = pos_;
  while (p < bytes_.size() && isSpace(bytes_[p])) ++p;
  std::size_t end = p;
  while (end < bytes_.size() && !isSpace(bytes_[end])) ++end;
  return equalsIgnoreCase(bytes_.substr(p, end - p), keyword);
}

std::uint64_t Cursor::readCount(std::string_view what) {
  const std::string_view token = requireToken(what);
  if (token.front() == '-') fail(std::string(what) + " " + quoted(token) + " is negative");
  std::uint64_t value = 0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec == std::errc::result_out_of_range) fail(std::string(what) + " " + quoted(token) + " is too large");
  if (ec != std::errc() || ptr != token.data() + token.size())
    fail(std::string(what) + " must be a non-negative integer, got " + quoted(token));
  return value;
}

std::int64_t Cursor::readInteger(std::string_view what, std::int64_t minValue, std::int64_t maxValue) {
  return parseInteger(requireToken(what), what, minValue, maxValue);
}

std::int64_t Cursor::parseInteger(std::string_view token, std::string_view what, std::int64_t minValue,
                                  std::int64_t maxValue) const {
  std::int64_t value = 0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || ptr != token.data() + token.size())
    fail(std::string(what) + " must be an integer, got " + quoted(token));
  if (value < minValue || value > maxValue)
    fail(std::string(what) + " " + std::to_string(value) + " is outside [" + std::to_string(minValue) + ", " +
         std::to_string(maxValue) + "]");
  return value;
}

std::string Cursor::linePlace(std::size_t pos) const {
  const std::size_t end = std::min(pos, bytes_.size());
  const auto newlines = std::count(bytes_.begin(), bytes_.begin() + static_cast<std::ptrdiff_t>(end), '\n');
  return "line " + std::to_string(newlines + 1);
}

void Cursor::fail(std::string_view what) const { failAtLine(tokenStart_, what); }

void Cursor::failAtLine(std::size_t pos, std::string_view what) const {
  throwInputError(source_, linePlace(pos), what);
}

void Cursor::failAtByte(std::size_t pos, std::string_view what) const {
  throwInputError(source_, "byte " + std::to_string(pos), what);
}

void Cursor::enterBinaryBlock(std::string_view what) {
  while (pos_ < bytes_.size() && bytes_[pos_] != '\n' && isSpace(bytes_[pos_])) ++pos_;
  if (pos_ >= bytes_.size())
    failAtByte(pos_, "unexpected end of file before the binary data of " + std::string(what));
  if (bytes_[pos_] != '\n') {
    tokenStart_ = pos_;
    std::size_t end = pos_;
    while (end < bytes_.size() && !isSpace(bytes_[end])) ++end;
    fail("unexpected " + quoted(bytes_.substr(pos_, end - pos_)) + " after the " + std::string(what) +
         " header");
  }
  ++pos_;
}

void Cursor::checkBinarySize(std::uint64_t count, std::size_t bytesPerValue, std::string_view what) const {
  if (count > remaining() / bytesPerValue)
    failAtByte(pos_, std::string(what) + " needs " + std::to_string(count) + " values of " +
                         std::to_string(bytesPerValue) + " bytes but only " + std::to_string(remaining()) +
                         " bytes remain (file truncated or count wrong)");
}

void Cursor::checkAsciiSize(std::uint64_t count, std::string_view what) const {
  // Every ASCII value takes at least one digit and one separator (the last may lack it).
  if (count > (remaining() + 1) / 2)
    failAtLine(pos_, std::string(what) + " declares " + std::to_string(count) + " values but only " +
                         std::to_string(remaining()) + " bytes remain (file truncated or count wrong)");
}

template <class T>
T Cursor::parseAsciiValue(const LegacyType& type, std::uint64_t index, std::uint64_t count, std::string_view what) {
  skipWhitespace();
  tokenStart_ = pos_;
  if (pos_ >= bytes_.size())
    fail("unexpected end of file in " + std::string(what) + " after " + std::to_string(index) + " of " +
         std::to_string(count) + " values");
  const char* const first = bytes_.data() + pos_;
  const char* const last = bytes_.data() + bytes_.size();
  // from_chars rejects a leading '+', which C stream input (and so VTK) accepts.
  const char* const start = (*first == '+' && first + 1 < last) ? first + 1 : first;
  std::from_chars_result result{};
  T value{};
  if (isFloating(type.type)) {
    if (type.type == ScalarType::Float32) {
      float parsed = 0.0f;
      result = std::from_chars(start, last, parsed);
      if (result.ec == std::errc::result_out_of_range)
        parsed = static_cast<float>(parseOutOfRange(std::string_view(start, static_cast<std::size_t>(result.ptr - start))));
      value = convertValue<T>(parsed);
    } else {
      double parsed = 0.0;
      result = std::from_chars(start, last, parsed);
      if (result.ec == std::errc::result_out_of_range)
        parsed = parseOutOfRange(std::string_view(start, static_cast<std::size_t>(result.ptr - start)));
      value = convertValue<T>(parsed);
    }
    if (result.ec == std::errc::result_out_of_range) result.ec = std::errc();
  } else if (type.type == ScalarType::UInt64) {
    std::uint64_t parsed = 0;
    result = std::from_chars(start, last, parsed);
    value = convertValue<T>(parsed);
  } else {
    std::int64_t parsed = 0;
    result = std::from_chars(start, last, parsed);
    value = convertValue<T>(parsed);
  }
  if (result.ec != std::errc() || (result.ptr != last && !isSpace(*result.ptr))) {
    const char* end = first;
    while (end < last && !isSpace(*end)) ++end;
    const std::string_view token(first, static_cast<std::size_t>(end - first));
    const char* const reason =
        result.ec == std::errc::result_out_of_range ? " is out of range for " : " is not a valid ";
    fail(std::string(what) + ": value " + std::to_string(index) + " " + quoted(token) + reason +
         std::string(xmlName(type.type)) + " number");
  }
  pos_ = static_cast<std::size_t>(result.ptr - bytes_.data());
  return value;
}

template <class T>
void Cursor::decodeBinary(const LegacyType& type, std::span<T> out) const {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes_.data() + pos_);
  const auto decodeAll = [&](std::size_t size, auto decode) {
    // Large blocks (points, connectivity, fields of 10^7 nodes) decode in parallel; each value
    // depends on its own bytes only, so the result is the same for any thread count.
    // Each chunk's bytes go back to the mapping once decoded: a block is never resident whole.
    parallelForChunks(out.size(), kDecodeGrain, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) out[i] = convertValue<T>(decode(p + i * size));
      release(bytes_.substr(pos_ + begin * size, (end - begin) * size));
    });
  };
  switch (type.type) {
    case ScalarType::Int8:
      decodeAll(1, [](const unsigned char* q) { return static_cast<std::int8_t>(q[0]); });
      break;
    case ScalarType::UInt8:
      decodeAll(1, [](const unsigned char* q) { return q[0]; });
      break;
    case ScalarType::Int16:
      decodeAll(2, [](const unsigned char* q) { return static_cast<std::int16_t>(loadBigEndian<2>(q)); });
      break;
    case ScalarType::UInt16:
      decodeAll(2, [](const unsigned char* q) { return static_cast<std::uint16_t>(loadBigEndian<2>(q)); });
      break;
    case ScalarType::Int32:
      decodeAll(4, [](const unsigned char* q) { return static_cast<std::int32_t>(loadBigEndian<4>(q)); });
      break;
    case ScalarType::UInt32:
      decodeAll(4, [](const unsigned char* q) { return static_cast<std::uint32_t>(loadBigEndian<4>(q)); });
      break;
    case ScalarType::Int64:
      decodeAll(8, [](const unsigned char* q) { return static_cast<std::int64_t>(loadBigEndian<8>(q)); });
      break;
    case ScalarType::UInt64:
      decodeAll(8, [](const unsigned char* q) { return loadBigEndian<8>(q); });
      break;
    case ScalarType::Float32:
      decodeAll(4, [](const unsigned char* q) {
        return std::bit_cast<float>(static_cast<std::uint32_t>(loadBigEndian<4>(q)));
      });
      break;
    case ScalarType::Float64:
      decodeAll(8, [](const unsigned char* q) { return std::bit_cast<double>(loadBigEndian<8>(q)); });
      break;
  }
}

template <class T>
std::vector<T> Cursor::readValues(const LegacyType& type, std::uint64_t count, std::string_view what) {
  std::vector<T> values;
  readValuesInto<T>(
      type, count,
      [&values](std::size_t n) {
        resizeInHugePages(values, n);
        return std::span<T>(values);
      },
      what);
  return values;
}

template <class T>
void Cursor::readValuesInto(const LegacyType& type, std::uint64_t count,
                            const std::function<std::span<T>(std::size_t)>& allocate, std::string_view what) {
  if (count == 0) return;  // as readValues: nothing read
  if (!binary_) {
    checkAsciiSize(count, what);
    charge(saturatingProduct(count, sizeof(T)), tokenStart_, what);
    const std::span<T> out = allocate(static_cast<std::size_t>(count));
    for (std::uint64_t i = 0; i < count; ++i)
      out[static_cast<std::size_t>(i)] = parseAsciiValue<T>(type, i, count, what);
    return;
  }
  enterBinaryBlock(what);
  const std::uint64_t bytes = type.bit ? count / 8 + (count % 8 != 0 ? 1 : 0) : count;
  checkBinarySize(bytes, type.bit ? 1 : type.binarySize, what);
  charge(saturatingProduct(count, sizeof(T)), tokenStart_, what);
  decodeBinaryBlock(type, allocate(static_cast<std::size_t>(count)));
}

template <class T>
void Cursor::decodeBinaryBlock(const LegacyType& type, std::span<T> out) {
  if (type.bit) {
    const auto* p = reinterpret_cast<const unsigned char*>(bytes_.data() + pos_);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<T>((p[i / 8] >> (7 - i % 8)) & 1u);
    pos_ += out.size() / 8 + (out.size() % 8 != 0 ? 1 : 0);
    return;
  }
  decodeBinary(type, out);
  pos_ += out.size() * type.binarySize;
}

std::string_view Cursor::readBinaryBlock(const LegacyType& type, std::uint64_t count, std::string_view what) {
  if (count == 0) return {};
  enterBinaryBlock(what);
  checkBinarySize(count, type.binarySize, what);
  const std::string_view block = bytes_.substr(pos_, static_cast<std::size_t>(count) * type.binarySize);
  pos_ += block.size();
  return block;
}

void Cursor::skipStrings(std::uint64_t count, std::string_view what) {
  if (count == 0) return;
  if (count > remaining())
    failAtLine(pos_, std::string(what) + " declares " + std::to_string(count) + " strings but only " +
                         std::to_string(remaining()) + " bytes remain");
  if (!binary_) {
    readLine();  // the rest of the header line
    for (std::uint64_t i = 0; i < count; ++i)
      if (!readLine()) failAtLine(pos_, "unexpected end of file in the strings of " + std::string(what));
    return;
  }
  enterBinaryBlock(what);
  const auto* p = reinterpret_cast<const unsigned char*>(bytes_.data());
  for (std::uint64_t i = 0; i < count; ++i) {
    if (pos_ >= bytes_.size()) failAtByte(pos_, "unexpected end of file in the strings of " + std::string(what));
    // VTK's length header: the top two bits of the first byte give its width (1, 2, 4 or 8 bytes).
    static constexpr std::array<std::size_t, 4> kHeaderBytes{8, 4, 2, 1};
    const std::size_t headerBytes = kHeaderBytes[p[pos_] >> 6];
    if (headerBytes > remaining()) failAtByte(pos_, "truncated string length in " + std::string(what));
    std::uint64_t length = 0;
    switch (headerBytes) {
      case 1: length = loadBigEndian<1>(p + pos_) & 0x3fu; break;
      case 2: length = loadBigEndian<2>(p + pos_) & 0x3fffu; break;
      case 4: length = loadBigEndian<4>(p + pos_) & 0x3fffffffu; break;
      default: length = loadBigEndian<8>(p + pos_); break;
    }
    const std::size_t start = pos_;
    pos_ += headerBytes;
    if (length > remaining())
      failAtByte(start, "string of " + std::to_string(length) + " bytes in " + std::string(what) +
                            " runs past the end of the file");
    pos_ += static_cast<std::size_t>(length);
  }
}

template std::vector<float> Cursor::readValues<float>(const LegacyType&, std::uint64_t, std::string_view);
template void Cursor::readValuesInto<float>(const LegacyType&, std::uint64_t,
                                            const std::function<std::span<float>(std::size_t)>&, std::string_view);
template std::vector<std::int64_t> Cursor::readValues<std::int64_t>(const LegacyType&, std::uint64_t,
                                                                    std::string_view);

}  // namespace vrf::io::legacy
