// All-or-nothing output folders for the scene generators (see output_folder.hpp).
#include "rpk/sim/output_folder.hpp"

#include <system_error>

#include "rpk/core/error.hpp"

namespace rpk::sim {

namespace fs = std::filesystem;

StagedOutputFolder::StagedOutputFolder(const fs::path& folder, bool force) {
  if (folder.empty()) throw InvalidArgument("output folder: empty path");
  target_ = folder.has_filename() ? folder : folder.parent_path();
  staging_ = target_;
  staging_ += ".tmp";
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    if (!fs::is_directory(target_)) throw IoError(target_, "exists and is not a folder");
    if (!fs::is_empty(target_) && !force) throw IoError(target_, "folder is not empty (use --force to replace it)");
  }
  const fs::path parent = target_.parent_path();
  if (!parent.empty() && !fs::is_directory(parent)) throw IoError(parent, "parent folder does not exist");
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec) throw IoError(staging_, "cannot create staging folder: " + ec.message());
}

StagedOutputFolder::~StagedOutputFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedOutputFolder::commit() {
  std::error_code ec;
  if (fs::exists(target_, ec)) fs::remove_all(target_, ec);
  if (ec) throw IoError(target_, "cannot replace existing folder: " + ec.message());
  fs::rename(staging_, target_, ec);
  if (ec) throw IoError(target_, "cannot move " + staging_.string() + " into place: " + ec.message());
  committed_ = true;
}

}  // namespace rpk::sim
