#pragma once
// Per-stage wall-clock timer (docs/design.md §1.9: the per-stage report shows what ran and what was skipped).
#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace anydim {

/// Accumulates seconds and call counts per named stage; a stage marked skipped shows as such.
class StageTimer {
public:
  struct Entry {
    double seconds = 0.0;
    long calls = 0;
    long skipped = 0;
    long iterations = 0; // solver iterations attributed to the stage, if any
  };

  /// RAII scope: time from construction to destruction is added to `stage`.
  class Scope {
  public:
    Scope(StageTimer& t, std::string stage)
        : t_(&t), stage_(std::move(stage)), start_(std::chrono::steady_clock::now()) {}
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;
    ~Scope() {
      auto& e = t_->entry(stage_);
      e.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      ++e.calls;
    }

  private:
    StageTimer* t_;
    std::string stage_;
    std::chrono::steady_clock::time_point start_;
  };

  [[nodiscard]] Scope scope(std::string stage) { return Scope(*this, std::move(stage)); }
  void skip(const std::string& stage) { ++entry(stage).skipped; }
  void add_iterations(const std::string& stage, long it) { entry(stage).iterations += it; }

  Entry& entry(const std::string& stage) {
    auto it = entries_.find(stage);
    if (it == entries_.end()) {
      order_.push_back(stage);
      it = entries_.emplace(stage, Entry{}).first;
    }
    return it->second;
  }
  [[nodiscard]] const std::vector<std::string>& stages() const { return order_; }
  [[nodiscard]] const Entry& at(const std::string& s) const { return entries_.at(s); }
  [[nodiscard]] bool has(const std::string& s) const { return entries_.count(s) != 0; }
  [[nodiscard]] double total() const {
    double s = 0;
    for (auto& [k, e] : entries_)
      s += e.seconds;
    return s;
  }
  void clear() {
    entries_.clear();
    order_.clear();
  }

private:
  std::map<std::string, Entry> entries_;
  std::vector<std::string> order_;
};

/// Monotonic clock reading in seconds (differences are elapsed times).
inline double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Seconds elapsed while calling f() (for benchmarks).
template <class F>
double time_call(F&& f) {
  auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace anydim
