#pragma once
/// \file Typed, strict access to the keys of one JSON object (from parseStrict): every reader
/// names the key's dotted path in its errors, and finish() refuses the keys nobody asked for.

#include <array>
#include <initializer_list>
#include <limits>
#include <set>
#include <string>
#include <string_view>
#include <utility>

#include "vrf/core/error.h"
#include "vrf/core/types.h"
#include "vrf/json/strict_parser.h"

namespace vrf::json {

class ObjectReader {
 public:
  /// `path` is the object's dotted key path ("" for the document root); `unknownKeyHint` is
  /// appended to "unknown key" (e.g. where the schema is documented).
  ObjectReader(const Json& object, std::string path, std::string_view source, std::string unknownKeyHint = {});

  [[noreturn]] void fail(std::string_view place, std::string_view what) const;
  /// The dotted path of `key` in this object (control characters escaped).
  std::string keyPath(std::string_view key) const;
  const std::string& path() const { return path_; }

  /// The value of `key`, or nullptr; either way the key counts as known.
  const Json* get(const std::string& key);
  bool has(const std::string& key) const { return object_.contains(key); }

  // Each reader leaves `out` alone when the key is absent and returns whether it was present.
  bool number(const std::string& key, double& out, double lo = -std::numeric_limits<double>::max(),
              double hi = std::numeric_limits<double>::max());
  bool integer(const std::string& key, int& out, int lo, int hi);
  bool boolean(const std::string& key, bool& out);
  /// true / false, or 0 / 1 as VisIt's and ParaView's Python print them.
  bool flag(const std::string& key, bool& out);
  bool string(const std::string& key, std::string& out);
  /// A string naming a file or an array: refused when it holds a NUL (the OS and every message
  /// would cut it there).
  bool nameOrPath(const std::string& key, std::string& out);
  bool vec3(const std::string& key, Vec3d& out);
  template <std::size_t N>
  bool numbers(const std::string& key, std::array<double, N>& out);
  template <typename Enum>
  bool choice(const std::string& key, Enum& out, std::initializer_list<std::pair<const char*, Enum>> options) {
    return choiceOf(key, out, options.begin(), options.end());
  }
  /// The same with a named table of the choices (shared with whatever documents them).
  template <typename Enum, std::size_t N>
  bool choice(const std::string& key, Enum& out, const std::array<std::pair<const char*, Enum>, N>& options) {
    return choiceOf(key, out, options.begin(), options.end());
  }
  /// A reader for the object under `key` (an empty object when absent).
  ObjectReader child(const std::string& key);

  /// Throws for the first key that no reader asked for.
  void finish() const;

 private:
  template <typename Enum>
  bool choiceOf(const std::string& key, Enum& out, const std::pair<const char*, Enum>* first,
                const std::pair<const char*, Enum>* last);
  void readNumbers(const std::string& key, const Json& value, double* out, std::size_t n) const;

  const Json& object_;
  std::string path_;
  std::string source_;
  std::string unknownKeyHint_;
  std::set<std::string> used_;
};

template <std::size_t N>
bool ObjectReader::numbers(const std::string& key, std::array<double, N>& out) {
  const Json* v = get(key);
  if (v == nullptr) return false;
  readNumbers(key, *v, out.data(), N);
  return true;
}

template <typename Enum>
bool ObjectReader::choiceOf(const std::string& key, Enum& out, const std::pair<const char*, Enum>* first,
                            const std::pair<const char*, Enum>* last) {
  const Json* v = get(key);
  if (v == nullptr) return false;
  std::string allowed;
  for (; first != last; ++first) {
    const auto& [name, value] = *first;
    if (v->is_string() && v->get_ref<const std::string&>() == name) {
      out = value;
      return true;
    }
    allowed += (allowed.empty() ? "" : ", ") + std::string(name);
  }
  fail(keyPath(key), "must be one of " + allowed + ", got " + v->dump());
}

}  // namespace vrf::json
