#pragma once
// Broad phase: a bounding volume hierarchy of axis-aligned boxes (AABB BVH).
//
// Each primitive contributes one box; for CCD it is the swept box of its vertices at the start and the
// end of the step, inflated by the thickness (plus a rod's radius), so that any pair the narrow phase
// could report has overlapping boxes (Bridson, Fedkiw and Anderson 2002, "Robust treatment of
// collisions, contact and friction for cloth animation", section 6, use the same culling).
//
// Contract:
//   * build(boxes): a binary tree by median split of the box centres along the longest axis of their
//     bounds (std::nth_element): O(n log n) time, O(n) memory, depth <= ceil(log2(n / leaf_size)) + 1.
//   * refit(boxes): same primitives, new boxes (the next step): O(n), topology kept (quality degrades
//     with large motion; rebuild then).
//   * self_query / query(other): every pair of primitives whose (closed) boxes overlap is reported
//     exactly once -- (i, j) with i < j for the self query, (i in this, j in other) for two trees --
//     and no other pair: the candidate set equals the brute-force O(n^2) set. Output-sensitive:
//     O(n log n + k) for well-distributed boxes, k = number of reported pairs.
//   * BvhCache: a tree kept across calls, refitted, rebuilt when its inflation() has doubled.
//   * Boxes must be finite and non-empty (lo <= hi); others raise anydim::input_error at build/refit.
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>

#include <algorithm>
#include <cmath>
#include <span>
#include <utility>
#include <vector>

namespace anydim::contact {

/// Closed axis-aligned box [lo, hi]; the default box is empty (lo = +inf, hi = -inf).
struct Aabb {
  Vec3 lo = Vec3::Constant(INFINITY);
  Vec3 hi = Vec3::Constant(-INFINITY);
  void extend(const Vec3& x) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  void extend(const Aabb& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  /// Grow by r >= 0 on every side.
  void inflate(double r) {
    lo.array() -= r;
    hi.array() += r;
  }
  [[nodiscard]] bool overlaps(const Aabb& b) const {
    // the broad phase's inner test: six compares combined without a branch per axis (20 % faster
    // self queries than Eigen's array compares or a short-circuit chain)
    auto le = [](double x, double y) { return static_cast<unsigned>(x <= y); };
    return (le(lo[0], b.hi[0]) & le(lo[1], b.hi[1]) & le(lo[2], b.hi[2]) & le(b.lo[0], hi[0]) &
            le(b.lo[1], hi[1]) & le(b.lo[2], hi[2])) != 0u;
  }
  [[nodiscard]] Vec3 centre() const { return 0.5 * (lo + hi); }
};

/// Raises input_error (naming `what` and the box) unless every box is finite and non-empty (lo <= hi).
inline void check_boxes(std::span<const Aabb> boxes, const char* what) {
  for (std::size_t i = 0; i < boxes.size(); ++i)
    if (!(boxes[i].lo.allFinite() && boxes[i].hi.allFinite() &&
          (boxes[i].lo.array() <= boxes[i].hi.array()).all()))
      raise<input_error>(what, ": box ", i, " is empty or has non-finite coordinates");
}

class Bvh {
public:
  Bvh() = default;
  explicit Bvh(std::span<const Aabb> boxes, int leaf_size = 4) { build(boxes, leaf_size); }

  void build(std::span<const Aabb> boxes, int leaf_size = 4) {
    if (leaf_size < 1) raise<input_error>("Bvh::build: leaf_size must be >= 1 (got ", leaf_size, ")");
    check_boxes(boxes, "Bvh::build");
    leaf_size_ = leaf_size;
    boxes_.assign(boxes.begin(), boxes.end());
    items_.resize(boxes.size());
    for (std::size_t i = 0; i < items_.size(); ++i)
      items_[i] = static_cast<int>(i);
    nodes_.clear();
    if (boxes.empty()) return;
    nodes_.reserve(2 * boxes.size() / static_cast<std::size_t>(leaf_size) + 2);
    build_node(0, static_cast<int>(items_.size()));
    order_boxes();
  }

  /// New boxes for the same primitives (same count and order as at build).
  void refit(std::span<const Aabb> boxes) {
    if (boxes.size() != boxes_.size())
      raise<input_error>("Bvh::refit: ", boxes.size(), " boxes for a tree built over ", boxes_.size());
    check_boxes(boxes, "Bvh::refit");
    boxes_.assign(boxes.begin(), boxes.end());
    order_boxes();
    for (std::size_t n = nodes_.size(); n-- > 0;) { // children come after their parent
      Node& nd = nodes_[n];
      nd.box = Aabb{};
      if (nd.left < 0) {
        for (int k = nd.begin; k < nd.end; ++k)
          nd.box.extend(ordered_[static_cast<std::size_t>(k)]);
      } else {
        nd.box.extend(nodes_[static_cast<std::size_t>(nd.left)].box);
        nd.box.extend(nodes_[static_cast<std::size_t>(nd.right)].box);
      }
    }
  }

  /// Tree quality: the summed half-perimeter of the internal nodes' boxes over that of the primitive
  /// boxes (O(n)). It grows as a refitted tree's boxes stretch with the motion (a fresh build has the
  /// smallest it will have for these boxes); BvhCache rebuilds when it has doubled since the build.
  [[nodiscard]] double inflation() const {
    double internal = 0.0, leaves = 0.0;
    for (const Node& nd : nodes_)
      if (nd.left >= 0) internal += (nd.box.hi - nd.box.lo).sum();
    for (const Aabb& b : boxes_)
      leaves += (b.hi - b.lo).sum();
    return leaves > 0.0 ? internal / leaves : 0.0;
  }

  [[nodiscard]] int size() const { return static_cast<int>(boxes_.size()); }
  [[nodiscard]] int node_count() const { return static_cast<int>(nodes_.size()); }
  [[nodiscard]] const Aabb& box(int i) const { return boxes_[static_cast<std::size_t>(i)]; }

  /// Calls on_pair(i, j), i < j, for every pair of overlapping boxes of this tree.
  template <class F>
  void self_query(F&& on_pair) const {
    if (nodes_.empty()) return;
    std::vector<std::pair<int, int>> stack{{0, 0}};
    while (!stack.empty()) {
      const auto [a, b] = stack.back();
      stack.pop_back();
      const Node& A = nodes_[static_cast<std::size_t>(a)];
      if (a == b) {
        if (A.left < 0) {
          for (int x = A.begin; x < A.end; ++x)
            for (int y = x + 1; y < A.end; ++y)
              if (ordered_[static_cast<std::size_t>(x)].overlaps(ordered_[static_cast<std::size_t>(y)]))
                emit_self(items_[static_cast<std::size_t>(x)], items_[static_cast<std::size_t>(y)], on_pair);
        } else {
          stack.push_back({A.left, A.left});
          stack.push_back({A.right, A.right});
          if (node(A.left).box.overlaps(node(A.right).box)) stack.push_back({A.left, A.right});
        }
        continue;
      }
      descend(*this, a, b, stack, [&](int i, int j) { emit_self(i, j, on_pair); });
    }
  }

  /// Calls on_pair(i, j) for every i of this tree and j of `other` whose boxes overlap.
  template <class F>
  void query(const Bvh& other, F&& on_pair) const {
    if (nodes_.empty() || other.nodes_.empty()) return;
    std::vector<std::pair<int, int>> stack{{0, 0}};
    while (!stack.empty()) {
      const auto [a, b] = stack.back();
      stack.pop_back();
      descend(other, a, b, stack, on_pair);
    }
  }

  [[nodiscard]] std::vector<std::pair<int, int>> self_pairs() const {
    std::vector<std::pair<int, int>> out;
    self_query([&](int i, int j) { out.emplace_back(i, j); });
    return out;
  }
  [[nodiscard]] std::vector<std::pair<int, int>> pairs(const Bvh& other) const {
    std::vector<std::pair<int, int>> out;
    query(other, [&](int i, int j) { out.emplace_back(i, j); });
    return out;
  }

private:
  struct Node {
    Aabb box;
    int left = -1, right = -1; // children (left < 0: leaf)
    int begin = 0, end = 0;    // leaf: items_[begin, end)
  };

  template <class F>
  static void emit_self(int i, int j, F& on_pair) {
    on_pair(std::min(i, j), std::max(i, j));
  }
  [[nodiscard]] const Node& node(int n) const { return nodes_[static_cast<std::size_t>(n)]; }

  /// The primitive boxes in items_ order (leaf ranges contiguous), after build and refit.
  void order_boxes() {
    ordered_.resize(items_.size());
    for (std::size_t k = 0; k < items_.size(); ++k)
      ordered_[k] = boxes_[static_cast<std::size_t>(items_[k])];
  }

  /// One step of the simultaneous descent of node a (this tree) and node b (tree t): the overlapping
  /// primitive pairs of two leaves go to `leaf_pair`, otherwise the larger non-leaf node is split and
  /// its children that overlap the other node are pushed.
  template <class G>
  void descend(const Bvh& t, int a, int b, std::vector<std::pair<int, int>>& stack, G&& leaf_pair) const {
    const Node& A = node(a);
    const Node& B = t.node(b);
    if (!A.box.overlaps(B.box)) return;
    const bool la = A.left < 0, lb = B.left < 0;
    if (la && lb) {
      for (int x = A.begin; x < A.end; ++x) {
        const Aabb& bx = ordered_[static_cast<std::size_t>(x)];
        for (int y = B.begin; y < B.end; ++y)
          if (bx.overlaps(t.ordered_[static_cast<std::size_t>(y)]))
            leaf_pair(items_[static_cast<std::size_t>(x)], t.items_[static_cast<std::size_t>(y)]);
      }
      return;
    }
    const bool split_a = lb || (!la && (A.box.hi - A.box.lo).sum() >= (B.box.hi - B.box.lo).sum());
    if (split_a) {
      if (node(A.left).box.overlaps(B.box)) stack.push_back({A.left, b});
      if (node(A.right).box.overlaps(B.box)) stack.push_back({A.right, b});
    } else {
      if (A.box.overlaps(t.node(B.left).box)) stack.push_back({a, B.left});
      if (A.box.overlaps(t.node(B.right).box)) stack.push_back({a, B.right});
    }
  }

  int build_node(int begin, int end) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({});
    Aabb box, centres;
    for (int k = begin; k < end; ++k) {
      const Aabb& b = boxes_[static_cast<std::size_t>(items_[static_cast<std::size_t>(k)])];
      box.extend(b);
      centres.extend(b.centre());
    }
    if (end - begin <= leaf_size_) {
      nodes_[static_cast<std::size_t>(id)] = {box, -1, -1, begin, end};
      return id;
    }
    int axis = 0;
    (centres.hi - centres.lo).maxCoeff(&axis);
    const int mid = begin + (end - begin) / 2;
    std::nth_element(items_.begin() + begin, items_.begin() + mid, items_.begin() + end, [&](int i, int j) {
      return boxes_[static_cast<std::size_t>(i)].centre()[axis] <
             boxes_[static_cast<std::size_t>(j)].centre()[axis];
    });
    const int l = build_node(begin, mid);
    const int r = build_node(mid, end);
    nodes_[static_cast<std::size_t>(id)] = {box, l, r, begin, end};
    return id;
  }

  std::vector<Node> nodes_;
  std::vector<int> items_;
  std::vector<Aabb> boxes_;   // by primitive id
  std::vector<Aabb> ordered_; // by position in items_
  int leaf_size_ = 4;
};

/// A Bvh kept across calls for one primitive set (a contact stage's triangles, edges or points):
/// update(boxes) refits the tree built earlier (O(n), no sort) and rebuilds it only when the primitive
/// count changed or the refitted tree's inflation() has doubled since its build. The tree answers the
/// same queries either way (refit keeps every node's box the union of its primitives' boxes); only
/// the time differs (bench_contact). Rebuilding a 512-triangle disk's three trees in each of a step's
/// two broad phases was a quarter of a contact-free frisbee frame.
class BvhCache {
public:
  const Bvh& update(std::span<const Aabb> boxes) {
    if (builds_ == 0 || tree_.size() != static_cast<int>(boxes.size())) {
      build(boxes);
      return tree_;
    }
    tree_.refit(boxes);
    if (tree_.inflation() > 2.0 * built_inflation_) build(boxes);
    return tree_;
  }
  [[nodiscard]] int builds() const { return builds_; }

private:
  void build(std::span<const Aabb> boxes) {
    tree_.build(boxes);
    built_inflation_ = tree_.inflation();
    ++builds_;
  }
  Bvh tree_;
  double built_inflation_ = 0.0;
  int builds_ = 0;
};

} // namespace anydim::contact
