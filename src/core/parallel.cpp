#include "rpk/core/parallel.hpp"

#include <algorithm>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

namespace rpk {

int resolve_num_threads(int num_threads) {
  if (num_threads > 0) return num_threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : int(hw);
}

void parallel_for(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body, const ParallelSettings& s) {
  if (n == 0) return;
  const std::size_t grain = std::max<std::size_t>(1, s.grain);
  const int threads = resolve_num_threads(s.num_threads);
  if (threads == 1 || n <= grain) {
    // Same chunk boundaries as the parallel path, so chunk-local state behaves identically.
    for (std::size_t b = 0; b < n; b += grain) body(b, std::min(n, b + grain));
    return;
  }
  const std::size_t chunks = (n + grain - 1) / grain;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t c = r.begin(); c != r.end(); ++c) body(c * grain, std::min(n, (c + 1) * grain));
    }, tbb::simple_partitioner());
  });
}

}  // namespace rpk
