// plot_error_time: turns an error-vs-time CSV (bench_curlflow_interp writes
// results/curlflow_interp.csv) into a log-log scatter PNG, one marker per row, one panel per value of
// the first column (2D / 3D), with the interpolant names as labels. Dependency free: it draws with
// the examples' PNG writer, so CI machines without matplotlib or gnuplot can make the figure.
//
//   plot_error_time [csv] [png] [--x column] [--y column] [--out DIR] [--quick]
// Defaults: results/curlflow_interp.csv, results/curlflow_interp.png, x = ns_per_query,
// y = linf_error. Like every program it writes a flat JSON summary, DIR/plot_error_time.json
// (default results/): panels, points, and per panel its points and decade ranges (--quick is
// accepted and changes nothing: the plot is instant). Bad input (missing file or column,
// non-positive value on a log axis) is an input_error naming the file, line and column.
#include "../examples/png.hpp"
#include "harness.hpp"

#include <anydim/core/errors.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace anydim;

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ','))
    out.push_back(cell);
  return out;
}

struct Point {
  double x, y;
  std::string label;
};

int column(const std::vector<std::string>& header, const std::string& name, const std::string& file) {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  raise<input_error>("plot_error_time: ", file, " has no column '", name, "'");
}

/// Decade range [lo, hi] (powers of ten) covering the values.
std::pair<double, double> decades(const std::vector<Point>& p, bool use_x) {
  double lo = 1e300, hi = -1e300;
  for (const auto& q : p) {
    const double v = std::log10(use_x ? q.x : q.y);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  lo = std::floor(lo);
  hi = std::ceil(hi);
  if (hi <= lo) hi = lo + 1;
  return {lo, hi};
}

} // namespace

int main(int argc, char** argv) {
  const bench::Args args(argc, argv, "plot_error_time"); // --out, --quick, --reps; the rest below
  std::string csv = "results/curlflow_interp.csv", out = "results/curlflow_interp.png";
  std::string xname = "ns_per_query", yname = "linf_error";
  std::vector<std::string> pos;
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& a = args.rest[i];
    if (a == "--x" && i + 1 < args.rest.size())
      xname = args.rest[++i];
    else if (a == "--y" && i + 1 < args.rest.size())
      yname = args.rest[++i];
    else
      pos.push_back(a);
  }
  if (!pos.empty()) csv = pos[0];
  if (pos.size() > 1) out = pos[1];
  try {
    std::ifstream f(csv);
    if (!f) raise<input_error>("plot_error_time: cannot open ", csv);
    std::string line;
    std::getline(f, line);
    const auto header = split(line);
    const int cx = column(header, xname, csv), cy = column(header, yname, csv);
    std::map<std::string, std::vector<Point>> panels;
    int ln = 1;
    while (std::getline(f, line)) {
      ++ln;
      if (line.empty()) continue;
      const auto c = split(line);
      if (static_cast<int>(c.size()) <= std::max(cx, cy))
        raise<input_error>("plot_error_time: ", csv, ":", ln, " has ", c.size(), " columns");
      const double x = std::stod(c[static_cast<std::size_t>(cx)]),
                   y = std::stod(c[static_cast<std::size_t>(cy)]);
      if (!(x > 0) || !(y > 0) || !std::isfinite(x) || !std::isfinite(y))
        raise<input_error>("plot_error_time: ", csv, ":", ln, ": values must be positive for a log axis (", x,
                           ", ", y, ")");
      panels[c[0]].push_back({x, y, c.size() > 1 ? c[1] : ""});
    }
    if (panels.empty()) raise<input_error>("plot_error_time: ", csv, " has no data rows");

    const int pw = 520, ph = 420, margin = 70;
    const std::vector<png::Rgb> palette = {{255, 255, 255}, {0, 0, 0},     {200, 200, 200}, {31, 119, 180},
                                           {214, 39, 40},   {44, 160, 44}, {148, 103, 189}, {255, 127, 14}};
    png::IndexedImage img(pw * static_cast<int>(panels.size()), ph, palette, 0);
    bench::Results res(args);
    res.set("panels", static_cast<double>(panels.size()));
    std::size_t points = 0;
    int p = 0;
    for (const auto& [name, pts] : panels) {
      const auto xr = decades(pts, true), yr = decades(pts, false);
      const double x0 = xr.first, x1 = xr.second, y0 = yr.first, y1 = yr.second;
      points += pts.size();
      res.set(name + "_points", static_cast<double>(pts.size()));
      res.set(name + "_x_decades", x1 - x0);
      res.set(name + "_y_decades", y1 - y0);
      const int left = p * pw + margin, right = (p + 1) * pw - 20, top = 30, bottom = ph - margin + 10;
      auto px = [&](double v) { return left + (std::log10(v) - x0) / (x1 - x0) * (right - left); };
      auto py = [&](double v) { return bottom - (std::log10(v) - y0) / (y1 - y0) * (bottom - top); };
      for (double d = x0; d <= x1 + 1e-9; d += 1) { // decade grid lines and labels
        const int X = static_cast<int>(px(std::pow(10.0, d)));
        img.rect(X, top, X, bottom, 2);
        img.text(X - 12, bottom + 8, "1E" + std::to_string(static_cast<int>(d)), 1, 2);
      }
      for (double d = y0; d <= y1 + 1e-9; d += 1) {
        const int Y = static_cast<int>(py(std::pow(10.0, d)));
        img.rect(left, Y, right, Y, 2);
        img.text(left - 60, Y - 7, "1E" + std::to_string(static_cast<int>(d)), 1, 2);
      }
      img.rect(left, bottom, right, bottom, 1);
      img.rect(left, top, left, bottom, 1);
      img.text(left, 8, name + ": " + yname + " VS " + xname, 1, 2);
      int k = 0;
      for (const auto& q : pts) {
        const auto c = static_cast<std::uint8_t>(3 + k % 5);
        img.dot(px(q.x), py(q.y), 9, c);
        img.text(static_cast<int>(px(q.x)) + 8, static_cast<int>(py(q.y)) - 6 + 14 * (k % 2), q.label, c, 1);
        ++k;
      }
      ++p;
    }
    png::write(out, img);
    std::printf("wrote %s (%zu panels)\n", out.c_str(), panels.size());
    res.set("points", static_cast<double>(points));
    res.write();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
