#pragma once
// Whole-file reading with one bulk read, and a line cursor for text formats. Readers parse from memory
// so that binary payloads are copied with precomputed offsets and text is parsed with std::from_chars.
#include <bit>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace rpk::io::internal {

/// The bytes of a file: memory-mapped (page cache, no copy) when possible, else read with one fread.
class FileBytes {
 public:
  FileBytes() = default;
  FileBytes(FileBytes&& o) noexcept { *this = std::move(o); }
  FileBytes& operator=(FileBytes&& o) noexcept;
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  ~FileBytes();
  std::string_view view() const { return {ptr_, size_}; }
  const char* data() const { return ptr_; }
  std::size_t size() const { return size_; }

 private:
  friend FileBytes read_file_bytes(const std::filesystem::path&, bool);
  const char* ptr_ = "";
  std::size_t size_ = 0;
  void* map_ = nullptr;
  std::unique_ptr<char[]> owned_;
};

/// Throws IoError for a missing file, a directory, or a short read. `empty_ok` = false rejects 0 bytes.
FileBytes read_file_bytes(const std::filesystem::path& path, bool empty_ok = false);

/// Lower-case extension including the dot (".ply"); ".gz" not special-cased.
std::string lower_extension(const std::filesystem::path& path);

/// Walks text one line at a time; line numbers start at 1. Strips a trailing '\r'.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text, std::size_t first_line = 1) : text_(text), next_line_(first_line) {}
  bool at_end() const { return pos_ >= text_.size(); }
  /// The next line (without terminator); advances. Precondition: !at_end().
  std::string_view next() {
    const std::size_t start = pos_;
    const char* nl = static_cast<const char*>(std::memchr(text_.data() + start, '\n', text_.size() - start));
    std::size_t end = nl ? std::size_t(nl - text_.data()) : text_.size();
    pos_ = nl ? end + 1 : end;
    line_ = next_line_++;
    if (end > start && text_[end - 1] == '\r') --end;
    return text_.substr(start, end - start);
  }
  std::size_t line() const { return line_; }          ///< number of the line last returned
  std::size_t offset() const { return pos_; }         ///< byte offset just past the last line
  std::string_view rest() const { return text_.substr(pos_); }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
  std::size_t next_line_ = 1;
};

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

/// Splits on blanks (spaces and tabs) into `out` (cleared first).
inline void split_blanks(std::string_view s, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  const std::size_t n = s.size();
  while (i < n) {
    while (i < n && is_space(s[i])) ++i;
    if (i >= n) break;
    const std::size_t start = i;
    while (i < n && !is_space(s[i])) ++i;
    out.push_back(s.substr(start, i - start));
  }
}

/// Splits on one delimiter character, trimming blanks around each field.
inline void split_on(std::string_view s, char delimiter, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t d = s.find(delimiter, start);
    out.push_back(trim(s.substr(start, d == std::string_view::npos ? std::string_view::npos : d - start)));
    if (d == std::string_view::npos) break;
    start = d + 1;
  }
}

/// Parses the whole token as a number (leading '+' allowed; "nan" / "inf" accepted for floats).
template <class T>
inline bool parse_number(std::string_view token, T& out) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  auto [ptr, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && ptr == e;
}

inline std::uint16_t byte_swap(std::uint16_t v) { return __builtin_bswap16(v); }
inline std::uint32_t byte_swap(std::uint32_t v) { return __builtin_bswap32(v); }
inline std::uint64_t byte_swap(std::uint64_t v) { return __builtin_bswap64(v); }

/// Loads a T from unaligned memory, byte-swapping when `swap`.
template <class T>
inline T load(const char* p, bool swap) {
  if constexpr (sizeof(T) == 1) {
    T v;
    std::memcpy(&v, p, 1);
    return v;
  } else {
    using U = std::conditional_t<sizeof(T) == 2, std::uint16_t, std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
    U u;
    std::memcpy(&u, p, sizeof(T));
    if (swap) u = byte_swap(u);
    T v;
    std::memcpy(&v, &u, sizeof(T));
    return v;
  }
}

/// Stores a T to unaligned memory, byte-swapping when `swap`.
template <class T>
inline void store(char* p, T value, bool swap) {
  if constexpr (sizeof(T) == 1) {
    std::memcpy(p, &value, 1);
  } else {
    using U = std::conditional_t<sizeof(T) == 2, std::uint16_t, std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
    U u;
    std::memcpy(&u, &value, sizeof(T));
    if (swap) u = byte_swap(u);
    std::memcpy(p, &u, sizeof(T));
  }
}

constexpr bool host_is_little_endian() { return std::endian::native == std::endian::little; }

/// Appends a number in shortest round-trip form (precision >= 9) or with `precision` significant digits.
inline void append_number(std::string& out, double value, int precision) {
  char buf[64];
  std::to_chars_result r;
  if (precision >= 17) r = std::to_chars(buf, buf + sizeof buf, value);
  else r = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, precision);
  out.append(buf, r.ptr);
}
inline void append_number(std::string& out, float value, int precision) {
  char buf[64];
  std::to_chars_result r;
  if (precision >= 9) r = std::to_chars(buf, buf + sizeof buf, value);
  else r = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, precision);
  out.append(buf, r.ptr);
}
template <class I>
  requires std::is_integral_v<I>
inline void append_number(std::string& out, I value, int /*precision*/ = 0) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, r.ptr);
}

/// Short printable quote of a token for error messages (at most 32 characters).
inline std::string quote(std::string_view token) {
  std::string s(token.substr(0, 32));
  if (token.size() > 32) s += "...";
  return "'" + s + "'";
}

}  // namespace rpk::io::internal
