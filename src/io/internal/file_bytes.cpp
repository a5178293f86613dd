// Whole-file bulk reading for the format readers (see file_bytes.hpp).
#include "io/internal/file_bytes.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"

namespace rpk::io::internal {

FileBytes& FileBytes::operator=(FileBytes&& o) noexcept {
  if (this != &o) {
    if (map_) ::munmap(map_, size_);
    ptr_ = o.ptr_;
    size_ = o.size_;
    map_ = o.map_;
    owned_ = std::move(o.owned_);
    o.ptr_ = "";
    o.size_ = 0;
    o.map_ = nullptr;
  }
  return *this;
}

FileBytes::~FileBytes() {
  if (map_) ::munmap(map_, size_);
}

FileBytes read_file_bytes(const std::filesystem::path& path, bool empty_ok) {
  require_readable_file(path);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(path, std::string("cannot open for reading: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    throw IoError(path, std::string("cannot determine the file size: ") + std::strerror(err));
  }
  FileBytes bytes;
  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    // Mapping avoids copying the payload and faulting in a fresh buffer; MAP_POPULATE maps it in one go.
    void* m = ::mmap(nullptr, std::size_t(st.st_size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (m != MAP_FAILED) {
      ::close(fd);
      bytes.map_ = m;
      bytes.ptr_ = static_cast<const char*>(m);
      bytes.size_ = std::size_t(st.st_size);
      return bytes;
    }
  }
  // Fallback (pipes, character devices, mmap refused): read everything.
  std::string buffer;
  char chunk[1 << 16];
  while (true) {
    const ssize_t got = ::read(fd, chunk, sizeof chunk);
    if (got < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw IoError(path, std::string("read failed: ") + std::strerror(err));
    }
    if (got == 0) break;
    buffer.append(chunk, std::size_t(got));
  }
  ::close(fd);
  bytes.size_ = buffer.size();
  bytes.owned_ = std::make_unique_for_overwrite<char[]>(buffer.size() + 1);
  std::memcpy(bytes.owned_.get(), buffer.data(), buffer.size());
  bytes.ptr_ = bytes.owned_.get();
  if (!empty_ok && bytes.size_ == 0) throw ParseError(path, 0, "file is empty");
  return bytes;
}

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

}  // namespace rpk::io::internal
