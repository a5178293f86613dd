#pragma once
// The one parallel backend (DESIGN rule 8): TBB, hidden behind this header. num_threads is applied per
// call through a task arena, never process-wide. Work is split into fixed chunks that do not depend on
// the thread count, and reductions fold the chunk results in chunk order, so results are identical
// for any num_threads.
#include <cstddef>
#include <functional>
#include <vector>

namespace rpk {

struct ParallelSettings {
  int num_threads = 0;        ///< 0 = all hardware threads, 1 = run inline on the caller
  std::size_t grain = 1024;   ///< items per chunk; chunk boundaries are fixed by this alone
};

/// Number of threads a call with `num_threads` would use (0 -> hardware concurrency).
int resolve_num_threads(int num_threads);

/// Calls body(begin, end) on disjoint chunks covering [0, n). Exceptions thrown by body propagate.
void parallel_for(std::size_t n, const std::function<void(std::size_t begin, std::size_t end)>& body,
                  const ParallelSettings& settings = {});

/// Deterministic reduction: map(begin, end) -> T per fixed chunk, then combine(acc, chunk) in order.
template <class T, class Map, class Combine>
T parallel_reduce(std::size_t n, T identity, Map&& map, Combine&& combine, const ParallelSettings& settings = {}) {
  const std::size_t grain = settings.grain == 0 ? 1 : settings.grain;
  const std::size_t chunks = (n + grain - 1) / grain;
  std::vector<T> partial(chunks, identity);
  ParallelSettings per_chunk = settings;
  per_chunk.grain = 1;
  parallel_for(
      chunks,
      [&](std::size_t cb, std::size_t ce) {
        for (std::size_t c = cb; c < ce; ++c) {
          const std::size_t b = c * grain;
          const std::size_t e = b + grain < n ? b + grain : n;
          partial[c] = map(b, e);
        }
      },
      per_chunk);
  T acc = identity;
  for (auto& p : partial) acc = combine(std::move(acc), std::move(p));
  return acc;
}

}  // namespace rpk
