#pragma once
// Writing without leaving partial output behind: data goes to a temporary file next to the target,
// which is renamed over the target only when everything was written and flushed. If the writer throws
// or is destroyed before commit(), the temporary is removed and the target is untouched.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>

namespace rpk::io {

class AtomicFile {
 public:
  /// Opens "<path>.tmp-<pid>-<n>" for writing (binary). Throws IoError if the folder does not exist,
  /// `path` is a directory, or the file cannot be created.
  explicit AtomicFile(const std::filesystem::path& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return stream_; }
  /// Flush, check for write errors, rename over the target. Throws IoError on failure.
  void commit();
  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temporary() const { return temporary_; }

 private:
  std::filesystem::path target_, temporary_;
  std::ofstream stream_;
  bool committed_ = false;
};

/// Convenience: write(stream) then commit.
void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

/// Throws IoError unless `path` is an existing regular file (names "does not exist" / "is a directory").
void require_readable_file(const std::filesystem::path& path);

}  // namespace rpk::io
