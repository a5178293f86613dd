#pragma once
// A scene's output folder written all-or-nothing: files go into "<folder>.tmp", which is renamed to
// <folder> on commit(); if the writer throws, the staging folder is removed and nothing is left.
#include <filesystem>

namespace rpk::sim {

class StagedOutputFolder {
 public:
  /// Throws IoError if `folder` exists and is not an empty directory, unless `force` (then the old
  /// folder is replaced on commit). Creates a fresh "<folder>.tmp".
  StagedOutputFolder(const std::filesystem::path& folder, bool force);
  ~StagedOutputFolder();
  StagedOutputFolder(const StagedOutputFolder&) = delete;
  StagedOutputFolder& operator=(const StagedOutputFolder&) = delete;

  /// Where to write now.
  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  /// Moves the staging folder to the target. Throws IoError on failure.
  void commit();

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

}  // namespace rpk::sim
