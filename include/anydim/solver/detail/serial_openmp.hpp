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
//
// Serial regions without a team (GOMP_parallel below): a libgomp region of one thread still
// allocates a team and ends in a barrier whose last arrival always issues futex(FUTEX_WAKE), a system
// call. CHOLMOD opens several regions per supernode (about 8 k per factorisation of the shell's
// sparsified preconditioner), and in this project's VM a system call is expensive: 14.7 -> 7.0 ms per
// factorisation of that matrix (77 Mflop) and 24.4 -> 17.1 ms for the shell Hessian (297 Mflop) when
// the regions run as plain calls. So this header defines GOMP_parallel, libgomp's entry point for
// `#pragma omp parallel` (the only one CHOLMOD imports besides omp_get_num_threads/thread_num): the
// executable's definition takes precedence over libgomp's for every shared library (ELF symbol
// interposition; ld exports it because libcholmod references it). Inside a SerialOpenMPScope and
// outside any OpenMP team (omp_get_num_threads() == 1) it calls the outlined region once on the
// calling thread, which is what a one-thread team executes (worksharing loops see 1 thread and
// thread 0; barriers without a team return at once); everywhere else it forwards to libgomp's
// GOMP_parallel (dlsym RTLD_NEXT), so the host application's OpenMP is unchanged. Define
// ANYDIM_NO_GOMP_INTERPOSE to leave the symbol alone (e.g. when linking libgomp statically).
#if defined(__unix__) || defined(__APPLE__)
#include <dlfcn.h>
#endif
#include <utility>

namespace anydim::detail {

/// > 0 while the calling thread is inside a SerialOpenMPScope.
inline thread_local int serial_openmp_depth = 0;
/// OpenMP regions the calling thread ran as plain calls (GOMP_parallel below) so far.
inline thread_local long serial_openmp_regions = 0;

class SerialOpenMPScope {
public:
  SerialOpenMPScope() {
    ++serial_openmp_depth;
    const Api& a = api();
    if (!a.ok) return;
    active_ = true;
    dynamic_ = a.get_dynamic();
    threads_ = a.get_max_threads();
    a.set_dynamic(1);
    a.set_num_threads(1);
  }
  ~SerialOpenMPScope() {
    --serial_openmp_depth;
    if (!active_) return;
    const Api& a = api();
    a.set_dynamic(dynamic_);
    a.set_num_threads(threads_);
  }
  SerialOpenMPScope(const SerialOpenMPScope&) = delete;
  SerialOpenMPScope& operator=(const SerialOpenMPScope&) = delete;

  /// True when this process's GOMP_parallel is the one below (the regions then run without a team).
  [[nodiscard]] static bool interposed();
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

#if !defined(ANYDIM_NO_GOMP_INTERPOSE) && defined(__linux__) && defined(__GNUC__)
extern "C" {
// libgomp's ABI: GOMP_parallel(fn, data, num_threads, flags) runs fn(data) on a team (header comment)
__attribute__((used, visibility("default"))) inline void GOMP_parallel(void (*fn)(void*), void* data,
                                                                       unsigned num_threads, unsigned flags) {
  using Parallel = void (*)(void (*)(void*), void*, unsigned, unsigned);
  using Count = int (*)();
  static const Parallel real = [] {
    void* f = dlvsym(RTLD_NEXT, "GOMP_parallel", "GOMP_4.0");
    if (!f) f = dlsym(RTLD_NEXT, "GOMP_parallel");
    return reinterpret_cast<Parallel>(f);
  }();
  static const Count team_size = [] {
    return reinterpret_cast<Count>(dlsym(RTLD_DEFAULT, "omp_get_num_threads"));
  }();
  if (!real || (anydim::detail::serial_openmp_depth > 0 && team_size && team_size() == 1)) {
    // one thread, no enclosing team: the region's body once, here (no libgomp: nothing else can run it)
    ++anydim::detail::serial_openmp_regions;
    fn(data);
    return;
  }
  real(fn, data, num_threads, flags);
}
}
inline bool anydim::detail::SerialOpenMPScope::interposed() {
  return dlsym(RTLD_DEFAULT, "GOMP_parallel") == reinterpret_cast<void*>(&GOMP_parallel);
}
#else
inline bool anydim::detail::SerialOpenMPScope::interposed() {
  return false;
}
#endif
