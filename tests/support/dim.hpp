#pragma once
// A grid dimension as a type, for TEST_CASE_TEMPLATE over D = 2, 3 (one definition for every suite).
namespace anydim::test {

template <int D_>
struct Dim {
  static constexpr int value = D_;
  static constexpr int D = D_;
};

} // namespace anydim::test
