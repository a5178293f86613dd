#pragma once
// Little-endian binary helpers shared by the trained-model files (.rpkm vector pairs, .rpkp PPF): typed
// writes, and a bounds-checked reader whose errors name the file, the field and the byte offset.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <string>
#include "rpk/core/error.hpp"
#include "rpk/core/point_cloud.hpp"

namespace rpk::recognition::internal {

template <class T>
void put(std::ostream& os, const T& v) { os.write(reinterpret_cast<const char*>(&v), sizeof(T)); }
inline void put_vec(std::ostream& os, const Vector3f& v) { for (int i = 0; i < 3; ++i) put(os, v[i]); }

/// What opens every model file: four magic bytes, the format version and the model name.
struct ModelFileHeader {
  const char* magic;        ///< 4 bytes, e.g. "RPKM"
  std::uint32_t version;
  const char* kind;         ///< for messages: "vector-pair model", "PPF model"
  const char* train_command;  ///< what writes one: "rpk recognize train"
};

inline void put_header(std::ostream& os, const ModelFileHeader& h, const std::string& name) {
  os.write(h.magic, 4);
  put(os, h.version);
  put(os, std::uint64_t(name.size()));
  os.write(name.data(), std::streamsize(name.size()));
}

/// Reads a whole model file's bytes field by field; throws ParseError naming the file on truncation.
class ModelFileReader {
 public:
  ModelFileReader(std::string data, std::filesystem::path path) : data_(std::move(data)), path_(std::move(path)) {}
  template <class T>
  T get(const char* field) {
    if (pos_ + sizeof(T) > data_.size())
      throw ParseError(path_, 0, "truncated model file: reading '" + std::string(field) + "' at byte " + std::to_string(pos_));
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  Vector3f vec(const char* field) {
    Vector3f v;
    for (int i = 0; i < 3; ++i) v[i] = get<float>(field);
    return v;
  }
  /// A count of items of `item_bytes` each; more than the rest of the file holds is corrupt.
  std::uint64_t count(const char* field, std::uint64_t item_bytes) {
    const auto n = get<std::uint64_t>(field);
    if (item_bytes > 0 && n > (data_.size() - pos_) / item_bytes)
      throw ParseError(path_, 0, "truncated or corrupt model file: count of '" + std::string(field) + "' (" + std::to_string(n) +
                                     ") exceeds the file size");
    return n;
  }
  /// Checks the magic and the version of `h` and returns the model name; ParseError naming the file otherwise.
  std::string header(const ModelFileHeader& h) {
    char magic[4];
    for (char& c : magic) c = get<char>("magic");
    if (std::memcmp(magic, h.magic, 4) != 0)
      throw ParseError(path_, 0, "not an rpk " + std::string(h.kind) + " (magic '" + std::string(h.magic, 4) + "' expected; `" +
                                     h.train_command + "` writes one)");
    const auto version = get<std::uint32_t>("version");
    if (version != h.version)
      throw ParseError(path_, 0, std::string(h.kind) + " file version " + std::to_string(version) + " is not supported (this rpk reads version " +
                                     std::to_string(h.version) + "; retrain with `" + h.train_command + "`)");
    std::string name;
    const auto name_len = count("name", 1);
    for (std::uint64_t i = 0; i < name_len; ++i) name.push_back(get<char>("name"));
    return name;
  }
  std::size_t pos() const { return pos_; }
  std::size_t size() const { return data_.size(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::string data_;
  std::filesystem::path path_;
  std::size_t pos_ = 0;
};

/// The bytes of `path`; IoError when it is missing, a directory or unreadable.
std::string read_model_file_bytes(const std::filesystem::path& path);

}  // namespace rpk::recognition::internal
