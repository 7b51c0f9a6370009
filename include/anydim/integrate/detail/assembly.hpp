#pragma once
// Sparse assembly of an ElasticModel's energy, gradient and Hessian on a pattern built once.
//
// The pattern (lower triangle, CSC) covers every (free DOF, free DOF) pair touched by a stencil plus
// the full 3x3 block of every free vertex (contact) and every free diagonal (mass). For each stencil
// an offset table maps local Hessian entry (a, b) to its slot in the value array (-1 when a DOF is
// fixed or the entry is in the upper triangle), so an assembly is: evaluate all stencils in
// parallel into per-stencil buffers, then scatter with precomputed offsets. The pattern and with it
// the solver's symbolic factorisation are reused across Newton iterations and steps; they are
// rebuilt only when the set of fixed DOFs changes.
#include <anydim/core/errors.hpp>
#include <anydim/core/parallel.hpp>
#include <anydim/elastic/energy_concepts.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <Eigen/SparseCore>
#include <tuple>
#include <vector>

namespace anydim::detail {

template <class Model>
class Assembler;

template <template <class...> class M, class... Terms>
class Assembler<M<Terms...>> {
public:
  using Model = M<Terms...>;
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  static constexpr std::size_t term_count = sizeof...(Terms);

  struct Failure {
    bool ok = true;
    std::size_t term = 0;
    std::size_t stencil = 0;
  };

  /// free_index[d] = index of DOF d among the free DOFs, or -1 when it is fixed (pinned/scripted).
  void build(const Model& model, const std::vector<int>& free_index, int free_count) {
    free_index_ = free_index;
    free_count_ = free_count;
    const DofLayout& L = model.layout();
    std::vector<std::int64_t> keys; // col * n + row, row >= col
    auto push = [&](int ra, int rb) {
      if (ra < 0 || rb < 0) return;
      const int r = std::max(ra, rb), c = std::min(ra, rb);
      keys.push_back(static_cast<std::int64_t>(c) * free_count + r);
    };
    for (int d = 0; d < L.size(); ++d)
      push(free_index[static_cast<std::size_t>(d)], free_index[static_cast<std::size_t>(d)]);
    for (int v = 0; v < L.vertices; ++v)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < a; ++b)
          push(free_index[static_cast<std::size_t>(3 * v + a)],
               free_index[static_cast<std::size_t>(3 * v + b)]);
    std::apply(
        [&](const auto&... t) {
          (
              [&](const auto& term) {
                using T = std::decay_t<decltype(term)>;
                constexpr int N = T::stencil_dofs;
                for (std::size_t i = 0; i < term.size(); ++i) {
                  const auto dofs = term.dofs(i);
                  for (int a = 0; a < N; ++a) {
                    const int fa = free_index[static_cast<std::size_t>(dofs[static_cast<std::size_t>(a)])];
                    if (fa < 0) continue;
                    for (int b = 0; b <= a; ++b)
                      push(fa, free_index[static_cast<std::size_t>(dofs[static_cast<std::size_t>(b)])]);
                  }
                }
              }(t),
              ...);
        },
        model.terms());
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    matrix_ = Matrix(free_count, free_count);
    matrix_.resizeNonZeros(static_cast<Eigen::Index>(keys.size()));
    int* outer = matrix_.outerIndexPtr();
    int* inner = matrix_.innerIndexPtr();
    std::fill(outer, outer + free_count + 1, 0);
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const int c = static_cast<int>(keys[k] / free_count), r = static_cast<int>(keys[k] % free_count);
      inner[k] = r;
      ++outer[c + 1];
    }
    for (int c = 0; c < free_count; ++c)
      outer[c + 1] += outer[c];
    std::fill(matrix_.valuePtr(), matrix_.valuePtr() + keys.size(), 0.0);
    // offsets
    diagonal_.assign(static_cast<std::size_t>(free_count), -1);
    for (int f = 0; f < free_count; ++f)
      diagonal_[static_cast<std::size_t>(f)] = slot(f, f);
    vertex_blocks_.assign(static_cast<std::size_t>(9 * L.vertices), -1);
    for (int v = 0; v < L.vertices; ++v)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const int fa = free_index[static_cast<std::size_t>(3 * v + a)],
                    fb = free_index[static_cast<std::size_t>(3 * v + b)];
          if (fa >= 0 && fb >= 0 && fa >= fb)
            vertex_blocks_[static_cast<std::size_t>(9 * v + 3 * a + b)] = slot(fa, fb);
        }
    build_offsets(model, std::index_sequence_for<Terms...>{});
    built_ = true;
  }

  [[nodiscard]] bool built() const { return built_; }
  [[nodiscard]] Matrix& matrix() { return matrix_; }
  [[nodiscard]] const std::vector<int>& free_index() const { return free_index_; }
  [[nodiscard]] int free_count() const { return free_count_; }
  /// Value slot of free diagonal f.
  [[nodiscard]] int diagonal(int f) const { return diagonal_[static_cast<std::size_t>(f)]; }
  /// Value slot of vertex v's entry (a, b) (lower triangle in free numbering) or -1.
  [[nodiscard]] int vertex_block(int v, int a, int b) const {
    return vertex_blocks_[static_cast<std::size_t>(9 * v + 3 * a + b)];
  }
  [[nodiscard]] std::size_t stencil_count() const {
    std::size_t n = 0;
    std::apply([&](const auto&... b) { ((n += b.size()), ...); }, buffers_);
    return n;
  }

  /// Energy at q (values only). Sets `failure` when a stencil is not admissible.
  double energy(const Model& model, const Eigen::VectorXd& q, Failure& failure) {
    return run(model, q, EvalRequest{EvalOrder::value, HessianProjection::none}, nullptr, nullptr, failure);
  }

  /// Energy, gradient (size layout.size(), all DOFs) and, when `values` is not null, the Hessian of
  /// the free DOFs added into `values` (the matrix's value array, zeroed by the caller).
  double assemble(const Model& model, const Eigen::VectorXd& q, const EvalRequest& req,
                  Eigen::VectorXd& gradient, double* values, Failure& failure) {
    return run(model, q, req, &gradient, values, failure);
  }

private:
  int slot(int r, int c) const {
    const int* inner = matrix_.innerIndexPtr();
    const int* b = inner + matrix_.outerIndexPtr()[c];
    const int* e = inner + matrix_.outerIndexPtr()[c + 1];
    const int* it = std::lower_bound(b, e, r);
    if (it == e || *it != r) raise<error>("Assembler: pattern misses entry (", r, ", ", c, ")");
    return static_cast<int>(it - inner);
  }

  template <std::size_t... I>
  void build_offsets(const Model& model, std::index_sequence<I...>) {
    (build_offsets_for<I>(std::get<I>(model.terms())), ...);
  }
  template <std::size_t I, class T>
  void build_offsets_for(const T& term) {
    constexpr int N = T::stencil_dofs;
    auto& off = offsets_[I];
    off.assign(term.size() * static_cast<std::size_t>(N * N), -1);
    for (std::size_t i = 0; i < term.size(); ++i) {
      const auto dofs = term.dofs(i);
      for (int a = 0; a < N; ++a)
        for (int b = 0; b < N; ++b) {
          const int fa = free_index_[static_cast<std::size_t>(dofs[static_cast<std::size_t>(a)])];
          const int fb = free_index_[static_cast<std::size_t>(dofs[static_cast<std::size_t>(b)])];
          if (fa >= 0 && fb >= 0 && fa >= fb)
            off[i * N * N + static_cast<std::size_t>(a * N + b)] = slot(fa, fb);
        }
    }
    std::get<I>(buffers_).resize(term.size());
    ok_[I].clear();
  }

  double run(const Model& model, const Eigen::VectorXd& q, const EvalRequest& req, Eigen::VectorXd* gradient,
             double* values, Failure& failure) {
    const Configuration c = model.configuration(q);
    double energy = 0.0;
    failure = Failure{};
    run_terms(model, c, req, gradient, values, failure, energy, std::index_sequence_for<Terms...>{});
    return energy;
  }

  template <std::size_t... I>
  void run_terms(const Model& model, const Configuration& c, const EvalRequest& req,
                 Eigen::VectorXd* gradient, double* values, Failure& failure, double& energy,
                 std::index_sequence<I...>) {
    (run_term<I>(std::get<I>(model.terms()), c, req, gradient, values, failure, energy), ...);
  }

  template <std::size_t I, class T>
  void run_term(const T& term, const Configuration& c, const EvalRequest& req, Eigen::VectorXd* gradient,
                double* values, Failure& failure, double& energy) {
    constexpr int N = T::stencil_dofs;
    const std::size_t n = term.size();
    if (n == 0 || !failure.ok) return; // an empty energy group costs nothing
    auto& buf = std::get<I>(buffers_);
    buf.resize(n);
    auto& ok = ok_[I];
    ok.assign(n, 1);
    parallel_for(
        0, static_cast<std::int64_t>(n),
        [&](std::int64_t i) {
          const auto s = static_cast<std::size_t>(i);
          ok[s] = term.evaluate(s, c, req, buf[s]) ? 1 : 0;
        },
        64);
    for (std::size_t i = 0; i < n; ++i)
      if (!ok[i]) {
        failure = Failure{false, I, i};
        return;
      }
    const auto& off = offsets_[I];
    for (std::size_t i = 0; i < n; ++i) {
      const LocalEnergy<N>& e = buf[i];
      energy += e.value;
      if (gradient) {
        const auto dofs = term.dofs(i);
        for (int a = 0; a < N; ++a)
          (*gradient)[dofs[static_cast<std::size_t>(a)]] += e.gradient[a];
      }
      if (values) {
        const int* o = off.data() + i * N * N;
        for (int a = 0; a < N; ++a)
          for (int b = 0; b < N; ++b) {
            const int s = o[a * N + b];
            if (s >= 0) values[s] += e.hessian(a, b);
          }
      }
    }
  }

  std::vector<int> free_index_;
  int free_count_ = 0;
  Matrix matrix_;
  std::vector<int> diagonal_;
  std::vector<int> vertex_blocks_;
  std::array<std::vector<int>, term_count> offsets_;
  std::array<std::vector<char>, term_count> ok_;
  std::tuple<std::vector<LocalEnergy<Terms::stencil_dofs>>...> buffers_;
  bool built_ = false;
};

} // namespace anydim::detail
