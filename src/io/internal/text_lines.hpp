#pragma once
// Small helpers for line-oriented text formats (trajectories, TUM index files): split a line into
// whitespace-separated fields, parse numbers strictly, and format doubles so they read back exactly.
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"

namespace rpk::io::internal {

/// Opens a text file for reading; IoError when it is missing, a directory or unreadable.
inline std::ifstream open_text_file(const std::filesystem::path& path) {
  require_readable_file(path);
  std::ifstream in(path);
  if (!in) throw IoError(path, "cannot open for reading");
  return in;
}

/// Whitespace-separated fields of a line (a trailing '\r' from CRLF files is whitespace too).
inline std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; };
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

/// True for lines a reader skips: blank or starting with '#' (after leading whitespace).
inline bool is_blank_or_comment(const std::vector<std::string_view>& fields) {
  return fields.empty() || fields.front().front() == '#';
}

/// A finite double, the whole field; ParseError naming `what` otherwise.
inline double parse_double(std::string_view field, const std::filesystem::path& path, std::size_t line, const char* what) {
  double value = 0.0;
  const char* first = field.data();
  const char* last = field.data() + field.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || ptr != last)
    throw ParseError(path, line, std::string("expected a number for ") + what + ", got '" + std::string(field) + "'");
  if (!std::isfinite(value))
    throw ParseError(path, line, std::string("expected a finite number for ") + what + ", got '" + std::string(field) + "'");
  return value;
}

/// An integer, the whole field.
inline long long parse_integer(std::string_view field, const std::filesystem::path& path, std::size_t line, const char* what) {
  long long value = 0;
  const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  if (ec != std::errc() || ptr != field.data() + field.size())
    throw ParseError(path, line, std::string("expected an integer for ") + what + ", got '" + std::string(field) + "'");
  return value;
}

/// Shortest decimal text that parses back to the same double (std::to_chars round-trip guarantee).
inline std::string format_double(double value) {
  char buffer[64];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (ec != std::errc()) throw InvalidArgument("format_double: value cannot be formatted");
  return std::string(buffer, ptr);
}

}  // namespace rpk::io::internal
