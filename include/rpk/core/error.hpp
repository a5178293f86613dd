#pragma once
// rpk's error hierarchy (DESIGN rule 7): bad arguments and bad files throw, with a message a user can
// act on. Expected algorithmic failures (too few matches, no convergence) go in result structs instead.
#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace rpk {

/// Base of every exception rpk throws on purpose.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// A function was called with arguments it cannot work with (empty cloud, negative radius, ...).
class InvalidArgument : public Error {
 public:
  explicit InvalidArgument(const std::string& message) : Error(message) {}
};

/// A file could not be opened, read or written (missing, a directory, permissions, short read).
class IoError : public Error {
 public:
  IoError(const std::filesystem::path& path, const std::string& what)
      : Error(path.string() + ": " + what), path_(path) {}
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// A file was readable but its content is not what its format promises. line == 0: no line applies
/// (binary payloads); the message then names the field or byte offset instead.
class ParseError : public IoError {
 public:
  ParseError(const std::filesystem::path& path, std::size_t line, const std::string& what)
      : IoError(path, (line > 0 ? "line " + std::to_string(line) + ": " : std::string()) + what), line_(line) {}
  std::size_t line() const { return line_; }

 private:
  std::size_t line_;
};

}  // namespace rpk
