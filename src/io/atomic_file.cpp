#include "rpk/io/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <system_error>

#include "rpk/core/error.hpp"

namespace rpk::io {

namespace {
std::atomic<unsigned> g_counter{0};
}

AtomicFile::AtomicFile(const std::filesystem::path& path) : target_(path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(path, "is a directory, expected a file to write");
  const auto parent = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(parent, ec)) throw IoError(path, "cannot write: folder '" + parent.string() + "' does not exist");
  temporary_ = path;
  temporary_ += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(g_counter++);
  stream_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!stream_) throw IoError(path, "cannot create file for writing");
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    stream_.close();
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);
  }
}

void AtomicFile::commit() {
  stream_.flush();
  const bool ok = bool(stream_);
  stream_.close();
  if (!ok || stream_.fail()) {
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);
    committed_ = true;
    throw IoError(target_, "write failed (disk full or I/O error)");
  }
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  committed_ = true;
  if (ec) {
    std::filesystem::remove(temporary_, ec);
    throw IoError(target_, "cannot rename temporary file into place: " + ec.message());
  }
}

void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write) {
  AtomicFile file(path);
  write(file.stream());
  file.commit();
}

void require_readable_file(const std::filesystem::path& path) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st)) throw IoError(path, "file does not exist");
  if (std::filesystem::is_directory(st)) throw IoError(path, "is a directory, expected a file");
  if (!std::filesystem::is_regular_file(st) && !std::filesystem::is_character_file(st) && !std::filesystem::is_fifo(st))
    throw IoError(path, "is not a regular file");
}

}  // namespace rpk::io
