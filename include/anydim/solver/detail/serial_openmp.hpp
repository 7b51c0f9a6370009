#pragma once
// Runs CHOLMOD's OpenMP regions on one thread (on the calling thread only, restored afterwards).
//
// Why: Debian's CHOLMOD 3.0 (SuiteSparse 5.12) opens `#pragma omp parallel for
// num_threads(CHOLMOD_OMP_NUM_THREADS)` regions -- 4 threads, compiled in, OMP_NUM_THREADS does not
// lower it -- around tiny loops inside every supernode (clearing the relative map, zeroing a
// supernode). Its dense work goes to BLAS, not to these loops. On a 2-core machine each region forks
// 4 threads onto 2 cores: bench_elastic's umbrella-sized shell (9549 DOFs, 297 Mflop per
// factorisation) measured 131 k context switches in 1.75 s and 68 ms per numeric factorisation;
// with this scope, 31 ms and 55 context switches (OMP_THREAD_LIMIT=1: 31 ms; a process-wide
// omp_set_max_active_levels(0) would save another 2 ms -- libgomp reads the load average once per
// region under dyn-var -- but it would serialise OpenMP in every thread of the host application).
//
// How: libgomp's thread count for a region with a num_threads clause is capped, when dyn-var is
// true, by min(nthreads-var, online CPUs - load average). Both ICVs are per thread, so setting
// dyn-var = true and nthreads-var = 1 on the calling thread serialises the regions it opens and
// nothing else in the process. The entry points are looked up in an already loaded libgomp
// (dlopen with RTLD_NOLOAD): no link dependency, and a no-op where CHOLMOD was built without OpenMP
// or with another runtime. An OpenMP-threaded BLAS (libopenblas0-openmp) called inside the scope
// would also see nthreads-var = 1 and run serial; the serial and pthreads OpenBLAS builds (the
// bootstrap installs the serial one) do not read these ICVs.
#if defined(__unix__) || defined(__APPLE__)
#include <dlfcn.h>
#endif
#include <utility>

namespace anydim::detail {

class SerialOpenMPScope {
public:
  SerialOpenMPScope() {
    const Api& a = api();
    if (!a.ok) return;
    active_ = true;
    dynamic_ = a.get_dynamic();
    threads_ = a.get_max_threads();
    a.set_dynamic(1);
    a.set_num_threads(1);
  }
  ~SerialOpenMPScope() {
    if (!active_) return;
    const Api& a = api();
    a.set_dynamic(dynamic_);
    a.set_num_threads(threads_);
  }
  SerialOpenMPScope(const SerialOpenMPScope&) = delete;
  SerialOpenMPScope& operator=(const SerialOpenMPScope&) = delete;

  /// True when libgomp is loaded in this process (the scope then has an effect).
  [[nodiscard]] static bool available() { return api().ok; }
  /// libgomp's (dyn-var, nthreads-var) of the calling thread; (-1, -1) when libgomp is not loaded.
  [[nodiscard]] static std::pair<int, int> calling_thread_icvs() {
    const Api& a = api();
    return a.ok ? std::pair<int, int>{a.get_dynamic(), a.get_max_threads()} : std::pair<int, int>{-1, -1};
  }

private:
  struct Api {
    int (*get_dynamic)() = nullptr;
    void (*set_dynamic)(int) = nullptr;
    int (*get_max_threads)() = nullptr;
    void (*set_num_threads)(int) = nullptr;
    bool ok = false;
  };
  static const Api& api() {
    static const Api a = [] {
      Api r;
#if defined(__unix__) || defined(__APPLE__)
      void* h = dlopen("libgomp.so.1", RTLD_LAZY | RTLD_NOLOAD);
      if (!h) return r;
      // POSIX guarantees that a dlsym result converts to a function pointer
      r.get_dynamic = reinterpret_cast<int (*)()>(dlsym(h, "omp_get_dynamic"));
      r.set_dynamic = reinterpret_cast<void (*)(int)>(dlsym(h, "omp_set_dynamic"));
      r.get_max_threads = reinterpret_cast<int (*)()>(dlsym(h, "omp_get_max_threads"));
      r.set_num_threads = reinterpret_cast<void (*)(int)>(dlsym(h, "omp_set_num_threads"));
      r.ok = r.get_dynamic && r.set_dynamic && r.get_max_threads && r.set_num_threads;
      dlclose(h); // RTLD_NOLOAD took a reference; CHOLMOD's dependency keeps the library loaded
#endif
      return r;
    }();
    return a;
  }
  bool active_ = false;
  int dynamic_ = 0;
  int threads_ = 1;
};

} // namespace anydim::detail
