#pragma once
// SparseMatrixOperator<T>: an Eigen sparse matrix as a LinearOperator (owns its matrix).
#include <anydim/core/errors.hpp>
#include <anydim/solver/solver_concepts.hpp>

#include <Eigen/SparseCore>
#include <utility>

namespace anydim {

template <class T>
requires Real<T>
class SparseMatrixOperator {
public:
  using Scalar = T;
  using Matrix = Eigen::SparseMatrix<T>;
  using Vector = DenseVector<T>;

  SparseMatrixOperator() = default;
  /// Throws input_error for a non-square matrix.
  explicit SparseMatrixOperator(Matrix A) : A_(std::move(A)) {
    if (A_.rows() != A_.cols())
      raise<input_error>("SparseMatrixOperator: matrix is ", A_.rows(), " x ", A_.cols(), ", not square");
  }

  [[nodiscard]] Eigen::Index rows() const { return A_.rows(); }
  void apply(const Vector& x, Vector& y) const { y.noalias() = A_ * x; }
  [[nodiscard]] const Matrix& matrix() const { return A_; }

private:
  Matrix A_;
};

static_assert(LinearOperator<SparseMatrixOperator<double>>);

} // namespace anydim
