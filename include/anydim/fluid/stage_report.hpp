#pragma once
// The per-stage report of the smoke solver (docs/design.md §1.9; thesis Tables 13.1-13.2: pressure
// projection, grid psi construction, particle advection, total): a StageTimer written as JSON --
// seconds, calls, skipped count, solver iterations and seconds per step for every stage, plus named
// counters (collisions, particles, ...). No JSON library needed.
#include <anydim/core/errors.hpp>
#include <anydim/core/timer.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace anydim {

using ReportCounters = std::vector<std::pair<std::string, double>>;

namespace detail {
inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
inline std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}
} // namespace detail

/// JSON object: {"steps": n, "total_seconds": t, "stages": {name: {seconds, calls, skipped,
/// iterations, seconds_per_step, ran}}, "counters": {name: value}}. Stages in first-use order.
inline std::string stage_report_json(const StageTimer& t, long steps, const ReportCounters& counters = {}) {
  using detail::json_number;
  using detail::json_string;
  std::string o = "{\n  \"steps\": " + std::to_string(steps) +
                  ",\n  \"total_seconds\": " + json_number(t.total()) + ",\n  \"stages\": {";
  const auto& names = t.stages();
  for (std::size_t k = 0; k < names.size(); ++k) {
    const auto& e = t.at(names[k]);
    o += (k ? ",\n    " : "\n    ") + json_string(names[k]) + ": {\"seconds\": " + json_number(e.seconds) +
         ", \"calls\": " + std::to_string(e.calls) + ", \"skipped\": " + std::to_string(e.skipped) +
         ", \"iterations\": " + std::to_string(e.iterations) +
         ", \"seconds_per_step\": " + json_number(steps > 0 ? e.seconds / steps : 0.0) +
         ", \"ran\": " + (e.calls > 0 ? "true" : "false") + "}";
  }
  o += names.empty() ? "},\n" : "\n  },\n";
  o += "  \"counters\": {";
  for (std::size_t k = 0; k < counters.size(); ++k)
    o += (k ? ", " : "") + json_string(counters[k].first) + ": " + json_number(counters[k].second);
  o += "}\n}\n";
  return o;
}

/// Writes stage_report_json to a file; throws io_error when it cannot be written.
inline void write_stage_report(const std::string& path, const StageTimer& t, long steps,
                               const ReportCounters& counters = {}) {
  std::ofstream f(path);
  if (!f) raise<io_error>("write_stage_report: cannot open '", path, "' for writing");
  f << stage_report_json(t, steps, counters);
  if (!f) raise<io_error>("write_stage_report: writing '", path, "' failed");
}

} // namespace anydim
