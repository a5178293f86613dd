#pragma once
// Progress reporting for long-running library calls. The library never prints (DESIGN rule 7); it calls
// this back and the CLI draws a bar on stderr.
#include <cstddef>
#include <functional>

namespace rpk {

/// Called with (items done, items total). May be empty.
using ProgressCallback = std::function<void(std::size_t done, std::size_t total)>;

}  // namespace rpk
