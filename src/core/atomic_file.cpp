#include "vrf/core/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>

#include "vrf/core/error.h"

namespace vrf {
namespace {

std::string systemReason() { return std::strerror(errno); }

}  // namespace

std::filesystem::path siblingScratchPath(const std::filesystem::path& target, std::string_view kind) {
  std::random_device device;
  // Built by appending: GCC 12 at -O3 reports a false -Wrestrict for "literal" + std::string.
  std::string name = ".";
  name += target.filename().string();
  name += '.';
  name += kind;
  name += '.';
  name += std::to_string(::getpid());
  name += '.';
  name += std::to_string(device() % 1000000u);
  return target.parent_path() / name;
}

AtomicOutputFile::AtomicOutputFile(std::filesystem::path target)
    : target_(std::move(target)), temporary_(siblingScratchPath(target_, "tmp")) {
  file_ = std::fopen(temporary_.c_str(), "wb");
  if (file_ == nullptr)
    throwInputError(target_.string(), "", "cannot create output file: " + systemReason());
}

AtomicOutputFile::~AtomicOutputFile() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove(temporary_, ignored);
  }
}

void AtomicOutputFile::write(std::span<const std::byte> bytes) {
  if (file_ == nullptr) throw InternalError(target_.string() + ": write after close");
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throwInputError(target_.string(), "", "write failed: " + systemReason());
  written_ += bytes.size();
}

void AtomicOutputFile::write(std::string_view text) {
  write(std::as_bytes(std::span<const char>(text.data(), text.size())));
}

void AtomicOutputFile::closeHandle() {
  if (file_ != nullptr) {
    const bool ok = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!ok) throwInputError(target_.string(), "", "close failed: " + systemReason());
  }
}

void AtomicOutputFile::commit() {
  if (file_ != nullptr) {
    if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0)
      throwInputError(target_.string(), "", "flush failed: " + systemReason());
    closeHandle();
  }
  std::error_code error;
  std::filesystem::rename(temporary_, target_, error);
  if (error) throwInputError(target_.string(), "", "cannot rename output into place: " + error.message());
  committed_ = true;
}

std::string readWholeFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInputError(path.string(), "", "cannot open: " + systemReason());
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  if (error || std::filesystem::is_directory(path))
    throwInputError(path.string(), "", "not a regular file");
  std::string bytes(size, '\0');
  if (size > 0 && !in.read(bytes.data(), static_cast<std::streamsize>(size)))
    throwInputError(path.string(), "", "read failed: " + systemReason());
  return bytes;
}

}  // namespace vrf
