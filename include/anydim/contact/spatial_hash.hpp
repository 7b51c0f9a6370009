#pragma once
// Broad phase: a uniform spatial hash of axis-aligned boxes, the alternative to the BVH (bvh.hpp).
//
// Each box is entered into every grid cell it overlaps; two boxes are candidates when they share a
// cell. A pair sharing several cells is reported only from the cell that holds the component-wise
// maximum of the two lower corners (a point of both boxes when they overlap), so no pair is reported
// twice without a set of seen pairs. The cell size is the mean largest extent of the boxes (the
// common choice for cloth: Teschner et al. 2003, "Optimized spatial hashing for collision detection
// of deformable objects"), enlarged where needed so that every axis has at most 2^21 cells and keys
// are injective; a box spanning more than 4096 cells is kept aside and tested against all boxes.
//
// Contract (as Bvh): self_query / query report every pair of boxes whose (closed) boxes overlap
// exactly once -- (i, j) with i < j for the self query, (i in a, j in b) for two sets -- and no other
// pair. Cost O(n + k + m) (m = cell entries made and visited), independent of the scene's history
// (nothing to refit or rebuild). Boxes must be finite and non-empty (lo <= hi) and their union less
// wide than the double range; others raise anydim::input_error.
#include <anydim/contact/bvh.hpp>
#include <anydim/core/errors.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace anydim::contact {

class SpatialHash {
public:
  static constexpr long max_cells_per_box = 4096;

  /// Every overlapping (i in a, j in b) pair, once.
  template <class F>
  static void query(std::span<const Aabb> a, std::span<const Aabb> b, F&& on_pair) {
    if (a.empty() || b.empty()) return;
    const Grid g = grid({a, b});
    const Table t = table(g, b);
    for (std::size_t i = 0; i < a.size(); ++i)
      visit(g, t, a[i], b, static_cast<int>(i), false, on_pair);
  }

  /// Every overlapping (i, j), i < j, once.
  template <class F>
  static void self_query(std::span<const Aabb> a, F&& on_pair) {
    if (a.size() < 2) return;
    const Grid g = grid({a, {}});
    const Table t = table(g, a);
    for (std::size_t i = 0; i < a.size(); ++i)
      visit(g, t, a[i], a, static_cast<int>(i), true, on_pair);
  }

private:
  struct Grid {
    Vec3 origin;
    double cell = 1.0;
  };
  using Cell = std::array<std::int64_t, 3>;
  /// Cell -> boxes, by open addressing on the (injective) cell key; the boxes of slot s are
  /// items[begin[s], begin[s] + count[s]). Filled in two passes (count, then place): O(m).
  struct Table {
    std::vector<std::uint64_t> keys; // slot -> cell key (empty_key: free)
    std::vector<std::size_t> begin;  // slot -> first item
    std::vector<int> count, items;
    std::vector<Cell> lo_cell;  // per box of the set: the cell of its lower corner
    std::vector<int> oversized; // boxes kept out of the table (ascending)
    std::uint64_t mask = 0;
    static constexpr std::uint64_t empty_key = ~std::uint64_t(0);
    [[nodiscard]] std::size_t slot(std::uint64_t k) const {
      std::size_t s = static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> 20) & mask;
      while (keys[s] != k && keys[s] != empty_key)
        s = (s + 1) & mask;
      return s;
    }
  };

  static Grid grid(std::array<std::span<const Aabb>, 2> sets) {
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    double extent = 0.0;
    std::size_t n = 0;
    for (const auto& s : sets) {
      check_boxes(s, "SpatialHash");
      for (const Aabb& b : s) {
        lo = lo.cwiseMin(b.lo);
        hi = hi.cwiseMax(b.hi);
        extent += (b.hi - b.lo).maxCoeff();
      }
      n += s.size();
    }
    Grid g;
    g.origin = lo;
    const double span = (hi - lo).maxCoeff();
    g.cell = std::max({extent / static_cast<double>(n), span / double((1 << 21) - 2), 1e-300});
    if (!(std::isfinite(span) && std::isfinite(g.cell))) // coordinates of magnitude ~1e308
      raise<input_error>("SpatialHash: the boxes span more than the double range (", span, ")");
    return g;
  }

  static std::int64_t coord(const Grid& g, double x, int k) {
    return static_cast<std::int64_t>(std::floor((x - g.origin[k]) / g.cell));
  }
  static Cell cell_of(const Grid& g, const Vec3& x) {
    return {coord(g, x[0], 0), coord(g, x[1], 1), coord(g, x[2], 2)};
  }
  static std::uint64_t key(const Cell& c) {
    return (std::uint64_t(c[0]) << 42) | (std::uint64_t(c[1]) << 21) | std::uint64_t(c[2]);
  }
  static long cell_count(const Cell& lo, const Cell& hi) {
    long n = 1;
    for (int k = 0; k < 3; ++k) {
      n *= static_cast<long>(hi[k] - lo[k] + 1);
      if (n > max_cells_per_box) return n;
    }
    return n;
  }

  template <class F>
  static void for_cells(const Cell& lo, const Cell& hi, F&& f) {
    for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
        for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
          f(Cell{x, y, z});
  }

  static Table table(const Grid& g, std::span<const Aabb> b) {
    Table t;
    std::vector<Cell> hi_cell(b.size());
    t.lo_cell.resize(b.size());
    std::size_t m = 0;
    for (std::size_t j = 0; j < b.size(); ++j) {
      t.lo_cell[j] = cell_of(g, b[j].lo);
      hi_cell[j] = cell_of(g, b[j].hi);
      const long n = cell_count(t.lo_cell[j], hi_cell[j]);
      if (n > max_cells_per_box)
        t.oversized.push_back(static_cast<int>(j));
      else
        m += static_cast<std::size_t>(n);
    }
    std::size_t size = 16;
    while (size < 2 * m)
      size *= 2;
    t.mask = size - 1;
    t.keys.assign(size, Table::empty_key);
    t.count.assign(size, 0);
    t.begin.assign(size, 0);
    auto in_table = [&](std::size_t j) {
      return t.oversized.empty() || !std::binary_search(t.oversized.begin(), t.oversized.end(), int(j));
    };
    for (std::size_t j = 0; j < b.size(); ++j) // pass 1: count the boxes per cell
      if (in_table(j))
        for_cells(t.lo_cell[j], hi_cell[j], [&](const Cell& c) {
          const std::uint64_t k = key(c);
          const std::size_t s = t.slot(k);
          t.keys[s] = k;
          ++t.count[s];
        });
    std::size_t offset = 0;
    for (std::size_t s = 0; s < size; ++s) {
      t.begin[s] = offset;
      offset += static_cast<std::size_t>(t.count[s]);
      t.count[s] = 0;
    }
    t.items.resize(offset);
    for (std::size_t j = 0; j < b.size(); ++j) // pass 2: place them
      if (in_table(j))
        for_cells(t.lo_cell[j], hi_cell[j], [&](const Cell& c) {
          const std::size_t s = t.slot(key(c));
          t.items[t.begin[s] + static_cast<std::size_t>(t.count[s]++)] = static_cast<int>(j);
        });
    return t;
  }

  /// Box i of the query set against the table of set b (self: only j > i, and i's own entries).
  template <class F>
  static void visit(const Grid& g, const Table& t, const Aabb& box, std::span<const Aabb> b, int i, bool self,
                    F& on_pair) {
    const Cell lo = cell_of(g, box.lo), hi = cell_of(g, box.hi);
    auto report = [&](int j) {
      if (self && j <= i) return;
      if (box.overlaps(b[static_cast<std::size_t>(j)])) on_pair(i, j);
    };
    if (cell_count(lo, hi) > max_cells_per_box) { // an oversized query box: against every box of b
      for (std::size_t j = 0; j < b.size(); ++j)
        report(static_cast<int>(j));
      return;
    }
    for (int j : t.oversized) // oversized boxes of b are not in the table
      report(j);
    for_cells(lo, hi, [&](const Cell& c) {
      const std::size_t s = t.slot(key(c));
      if (t.keys[s] == Table::empty_key) return;
      for (std::size_t q = t.begin[s], e = t.begin[s] + static_cast<std::size_t>(t.count[s]); q < e; ++q) {
        const int j = t.items[q];
        // report from the cell of the larger lower corner only (once per pair); floor is monotone,
        // so that cell is the component-wise maximum of the two lower corners' cells
        const Cell& o = t.lo_cell[static_cast<std::size_t>(j)];
        if (std::max(lo[0], o[0]) == c[0] && std::max(lo[1], o[1]) == c[1] && std::max(lo[2], o[2]) == c[2])
          report(j);
      }
    });
  }
};

} // namespace anydim::contact
