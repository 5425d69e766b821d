#pragma once
/// \file Byte serialization of trivially copyable values, spans and strings for the messages ranks
/// exchange (in the spirit of DIY's serialization.hpp): a writer that appends, a reader that
/// checks every read against the bytes left. Both ends run the same binary, so values travel in
/// native representation; a message too short (or too long, see BinaryReader::expectEnd) means
/// the two ends disagree on the layout, which is an InternalError naming the message.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace vrf::distributed {

/// Appends values to a growing byte buffer.
class BinaryWriter {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(std::as_bytes(std::span<const T>(&value, 1)));
  }
  /// The values only; the reader must know their count (send it first with put when it varies).
  template <class T>
  void putSpan(std::span<const T> values) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(std::as_bytes(values));
  }
  /// The length (64-bit), then the characters.
  void putString(const std::string& text);

  /// `bytes` more bytes at the end, returned for the caller to fill (gathering values straight
  /// into the message, without a staging copy). The pointer is valid until the next put.
  std::byte* extend(std::size_t bytes) {
    const std::size_t at = bytes_.size();
    bytes_.resize(at + bytes);
    return bytes_.data() + at;
  }
  /// Room for `bytes` in all, so that many puts do not reallocate.
  void reserve(std::size_t bytes) { bytes_.reserve(bytes); }
  std::size_t size() const { return bytes_.size(); }
  /// The bytes written; the writer is empty afterwards.
  std::vector<std::byte> take() { return std::move(bytes_); }

 private:
  // resize + memcpy rather than insert: GCC 12 reports a false -Wstringop-overflow for the
  // inlined insert of a one-byte value.
  void append(std::span<const std::byte> bytes) {
    if (bytes.empty()) return;
    const std::size_t at = bytes_.size();
    bytes_.resize(at + bytes.size());
    std::memcpy(bytes_.data() + at, bytes.data(), bytes.size());
  }
  std::vector<std::byte> bytes_;
};

/// Reads values back in the order they were written. `what` names the message in errors.
class BinaryReader {
 public:
  BinaryReader(std::span<const std::byte> bytes, std::string what) : bytes_(bytes), what_(std::move(what)) {}

  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, take(sizeof(T)).data(), sizeof(T));
    return value;
  }
  template <class T>
  void getSpan(std::span<T> out) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::span<const std::byte> bytes = take(out.size_bytes());
    if (!bytes.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
  }
  /// A count written with put<std::uint64_t>, checked against the bytes left: `count` elements of
  /// `elementBytes` each must still fit (so a corrupt count cannot drive a huge allocation).
  std::size_t getCount(std::size_t elementBytes);
  std::string getString();
  /// The next `count` bytes, in place (not aligned for any type: read values with memcpy).
  std::span<const std::byte> getBytes(std::size_t count) { return take(count); }

  std::size_t remaining() const { return bytes_.size() - offset_; }
  /// InternalError unless every byte was read.
  void expectEnd() const;

 private:
  std::span<const std::byte> take(std::size_t count);
  std::span<const std::byte> bytes_;
  std::size_t offset_ = 0;
  std::string what_;
};

}  // namespace vrf::distributed
