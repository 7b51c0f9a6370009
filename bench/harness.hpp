#pragma once
// Benchmark / experiment harness (docs/design.md §3): a human table on stdout and a flat JSON object
// (name -> number) in results/<program>.json (or where --out says). Timings are best-of-k wall
// clock; compare them as ratios within one run, never across machines.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace anydim::bench {

/// Command line shared by every program: --out DIR, --quick (smaller problem sizes), --reps K.
struct Args {
  std::string program;
  std::filesystem::path out = "results";
  bool quick = false;
  int reps = 3;
  std::vector<std::string> rest;

  Args(int argc, char** argv, std::string name) : program(std::move(name)) {
    for (int i = 1; i < argc; ++i) {
      std::string a = argv[i];
      if (a == "--out" && i + 1 < argc)
        out = argv[++i];
      else if (a == "--quick")
        quick = true;
      else if (a == "--reps" && i + 1 < argc)
        reps = std::max(1, std::atoi(argv[++i]));
      else
        rest.push_back(a);
    }
  }
  [[nodiscard]] bool has(const std::string& flag) const {
    return std::find(rest.begin(), rest.end(), flag) != rest.end();
  }
  [[nodiscard]] std::filesystem::path file(const std::string& name) const {
    std::filesystem::create_directories(out);
    return out / name;
  }
};

/// Flat name -> number results, written as JSON.
class Results {
public:
  explicit Results(const Args& args) : args_(args) {}
  void set(const std::string& key, double v) {
    if (!values_.count(key)) order_.push_back(key);
    values_[key] = v;
  }
  [[nodiscard]] double get(const std::string& key) const { return values_.at(key); }
  void write() const {
    const auto path = args_.file(args_.program + ".json");
    std::ofstream f(path);
    f << "{\n";
    for (std::size_t i = 0; i < order_.size(); ++i) {
      const double v = values_.at(order_[i]);
      f << "  \"" << order_[i] << "\": ";
      if (std::isfinite(v)) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.9g", v);
        f << buf;
      } else {
        f << "null";
      }
      f << (i + 1 < order_.size() ? ",\n" : "\n");
    }
    f << "}\n";
    std::printf("wrote %s\n", path.string().c_str());
  }

private:
  const Args& args_;
  std::map<std::string, double> values_;
  std::vector<std::string> order_;
};

/// Best wall-clock seconds of `reps` calls of f (after one warm-up call when warmup is true).
inline double best_of(int reps, const std::function<void()>& f, bool warmup = true) {
  if (warmup) f();
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

/// Fixed-width text table.
class Table {
public:
  explicit Table(std::vector<std::string> header) : header_(std::move(header)) {}
  void row(std::vector<std::string> r) { rows_.push_back(std::move(r)); }
  void print() const {
    std::vector<std::size_t> w(header_.size(), 0);
    auto upd = [&](const std::vector<std::string>& r) {
      for (std::size_t i = 0; i < r.size() && i < w.size(); ++i)
        w[i] = std::max(w[i], r[i].size());
    };
    upd(header_);
    for (auto& r : rows_)
      upd(r);
    auto line = [&](const std::vector<std::string>& r) {
      for (std::size_t i = 0; i < w.size(); ++i)
        std::printf("%-*s%s", static_cast<int>(w[i]), i < r.size() ? r[i].c_str() : "",
                    i + 1 < w.size() ? "  " : "\n");
    };
    line(header_);
    std::size_t total = 0;
    for (auto x : w)
      total += x + 2;
    std::printf("%s\n", std::string(total, '-').c_str());
    for (auto& r : rows_)
      line(r);
  }

private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

inline std::string fmt(double v, const char* f = "%.4g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

} // namespace anydim::bench
