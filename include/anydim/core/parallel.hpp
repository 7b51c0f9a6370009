#pragma once
// parallel_for over an index range: oneTBB when anydim::tbb is linked (ANYDIM_HAS_TBB), serial
// otherwise. The body must be safe to call concurrently for distinct indices.
#include <cstddef>
#include <cstdint>
#if defined(ANYDIM_HAS_TBB)
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#endif

namespace anydim {

/// Calls f(i) for i in [begin, end). `grain` is the smallest chunk handed to one task.
template <class F>
void parallel_for(std::int64_t begin, std::int64_t end, F&& f, std::int64_t grain = 256) {
  if (end <= begin) return;
#if defined(ANYDIM_HAS_TBB)
  if (end - begin > grain) {
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(begin, end, static_cast<std::size_t>(grain)),
                      [&](const tbb::blocked_range<std::int64_t>& r) {
                        for (std::int64_t i = r.begin(); i != r.end(); ++i) f(i);
                      });
    return;
  }
#else
  (void)grain;
#endif
  for (std::int64_t i = begin; i != end; ++i) f(i);
}

} // namespace anydim
