#pragma once
// Typed error hierarchy (docs/design.md §3): every error says what went wrong and where.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace anydim {

/// Base of every exception anydim throws.
class error : public std::runtime_error {
public:
  explicit error(const std::string& what) : std::runtime_error(what) {}
};

/// The caller passed something invalid: a malformed mesh, a NaN, a grid with no cells,
/// a field that is not divergence free where one is required...
class input_error : public error {
public:
  using error::error;
};

/// A linear or nonlinear solver failed (no convergence, indefinite matrix, breakdown).
class solver_error : public error {
public:
  using error::error;
};

/// A time step failed; the simulation state is the last good one.
class step_error : public error {
public:
  using error::error;
};

/// An I/O failure (missing file, parse error with line number).
class io_error : public error {
public:
  using error::error;
};

namespace detail {
template <class... A>
std::string concat(A&&... a) {
  std::ostringstream s;
  s.precision(17);
  (s << ... << std::forward<A>(a));
  return s.str();
}
} // namespace detail

/// Throw E with the concatenation of the arguments as message.
template <class E = input_error, class... A>
[[noreturn]] void raise(A&&... a) {
  throw E(detail::concat(std::forward<A>(a)...));
}

/// Throw input_error naming `what` when a value is not finite.
template <class T>
void require_finite(const T& v, const char* what) {
  if (!std::isfinite(static_cast<double>(v))) raise<input_error>(what, " is not finite (", v, ")");
}

} // namespace anydim
