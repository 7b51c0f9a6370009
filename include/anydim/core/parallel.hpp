#pragma once
// parallel_for over an index range: oneTBB when anydim::tbb is linked (ANYDIM_HAS_TBB), serial
// otherwise. The body must be safe to call concurrently for distinct indices.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>
#if defined(ANYDIM_HAS_TBB)
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#endif

namespace anydim {

#if defined(ANYDIM_HAS_TBB)
namespace detail {
/// Calls fn(ctx, b, e) on disjoint chunks [b, e) covering [begin, end), in parallel. Not a template:
/// TBB's task machinery (start_for, the auto partitioner's work balancing) is instantiated once per
/// program instead of once per parallel_for call site and body type; the body reaches it through
/// one indirect call per chunk (>= grain indices), its per-index loop stays inlined in the thunk.
inline void parallel_chunks(std::int64_t begin, std::int64_t end, std::int64_t grain,
                            void (*fn)(void*, std::int64_t, std::int64_t), void* ctx) {
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(begin, end, static_cast<std::size_t>(grain)),
                    [fn, ctx](const tbb::blocked_range<std::int64_t>& r) { fn(ctx, r.begin(), r.end()); });
}
} // namespace detail
#endif

/// Calls f(i) for i in [begin, end). `grain` is the smallest chunk handed to one task.
template <class F>
void parallel_for(std::int64_t begin, std::int64_t end, F&& f, std::int64_t grain = 256) {
  if (end <= begin) return;
#if defined(ANYDIM_HAS_TBB)
  if (end - begin > grain) {
    using Body = std::remove_reference_t<F>;
    detail::parallel_chunks(
        begin, end, grain,
        [](void* ctx, std::int64_t b, std::int64_t e) {
          Body& body = *static_cast<Body*>(ctx);
          for (std::int64_t i = b; i != e; ++i)
            body(i);
        },
        const_cast<void*>(static_cast<const void*>(std::addressof(f))));
    return;
  }
#else
  (void)grain;
#endif
  for (std::int64_t i = begin; i != end; ++i)
    f(i);
}

} // namespace anydim
