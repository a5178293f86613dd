#pragma once
// A progress bar on stderr, drawn only when stderr is a terminal, the work runs longer than about a
// second, and --quiet is off.
#include <chrono>
#include <cstddef>
#include <string>

namespace rpk::cli {

class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar();
  /// Update with items done of total; cheap to call often (redraws at most 10 times a second).
  void update(std::size_t done, std::size_t total);
  void finish();

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace rpk::cli
