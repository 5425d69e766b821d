#include "vrf/json/object_reader.h"

#include <cstdio>

namespace vrf::json {
namespace {

std::string formatNumber(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

}  // namespace

ObjectReader::ObjectReader(const Json& object, std::string path, std::string_view source, std::string unknownKeyHint)
    : object_(object), path_(std::move(path)), source_(source), unknownKeyHint_(std::move(unknownKeyHint)) {
  if (!object.is_object()) fail(path_.empty() ? "" : path_, "must be a JSON object");
}

void ObjectReader::fail(std::string_view place, std::string_view what) const { throwInputError(source_, place, what); }

std::string ObjectReader::keyPath(std::string_view key) const {
  return path_.empty() ? printable(key) : path_ + "." + printable(key);
}

const Json* ObjectReader::get(const std::string& key) {
  used_.insert(key);
  const auto it = object_.find(key);
  return it == object_.end() ? nullptr : &*it;
}

bool ObjectReader::number(const std::string& key, double& out, double lo, double hi) {
  const Json* v = get(key);
  if (v == nullptr) return false;
  if (!v->is_number()) fail(keyPath(key), "must be a number");
  const double x = v->get<double>();
  if (!(x >= lo && x <= hi))
    fail(keyPath(key), "must be in [" + formatNumber(lo) + ", " + formatNumber(hi) + "], got " + formatNumber(x));
  out = x;
  return true;
}

bool ObjectReader::integer(const std::string& key, int& out, int lo, int hi) {
  const Json* v = get(key);
  if (v == nullptr) return false;
  if (!v->is_number_integer()) fail(keyPath(key), "must be an integer");
  // Unsigned values past the signed range are out of range too, not wrapped negative.
  const bool huge = v->is_number_unsigned() && v->get<std::uint64_t>() > static_cast<std::uint64_t>(hi);
  const auto x = huge ? static_cast<long long>(hi) + 1 : v->get<long long>();
  if (x < lo || x > hi)
    fail(keyPath(key), "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v->dump());
  out = static_cast<int>(x);
  return true;
}

bool ObjectReader::boolean(const std::string& key, bool& out) {
  const Json* v = get(key);
  if (v == nullptr) return false;
  if (!v->is_boolean()) fail(keyPath(key), "must be true or false");
  out = v->get<bool>();
  return true;
}

bool ObjectReader::flag(const std::string& key, bool& out) {
  const Json* v = get(key);
  if (v == nullptr) return false;
  if (v->is_boolean())
    out = v->get<bool>();
  else if (v->is_number_integer() && (*v == 0 || *v == 1))
    out = *v == 1;
  else
    fail(keyPath(key), "must be true, false, 0 or 1");
  return true;
}

bool ObjectReader::string(const std::string& key, std::string& out) {
  const Json* v = get(key);
  if (v == nullptr) return false;
  if (!v->is_string()) fail(keyPath(key), "must be a string");
  out = v->get<std::string>();
  return true;
}

bool ObjectReader::nameOrPath(const std::string& key, std::string& out) {
  std::string text;
  if (!string(key, text)) return false;
  if (text.find('\0') != std::string::npos)
    fail(keyPath(key), "must not contain a NUL character (a name or path ends there), got \"" + printable(text) + "\"");
  out = std::move(text);
  return true;
}

bool ObjectReader::vec3(const std::string& key, Vec3d& out) {
  std::array<double, 3> a{};
  if (!numbers(key, a)) return false;
  out = Vec3d(a[0], a[1], a[2]);
  return true;
}

void ObjectReader::readNumbers(const std::string& key, const Json& value, double* out, std::size_t n) const {
  const std::string what = "must be an array of " + std::to_string(n) + " numbers";
  if (!value.is_array() || value.size() != n) fail(keyPath(key), what);
  for (std::size_t i = 0; i < n; ++i) {
    if (!value[i].is_number()) fail(keyPath(key), what);
    out[i] = value[i].get<double>();
  }
}

ObjectReader ObjectReader::child(const std::string& key) {
  static const Json kEmpty = Json::object();
  const Json* v = get(key);
  return ObjectReader(v != nullptr ? *v : kEmpty, keyPath(key), source_, unknownKeyHint_);
}

void ObjectReader::finish() const {
  for (const auto& [key, value] : object_.items())
    if (!used_.count(key)) fail(keyPath(key), unknownKeyHint_.empty() ? "unknown key" : "unknown key " + unknownKeyHint_);
}

}  // namespace vrf::json
