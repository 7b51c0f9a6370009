#pragma once
// Shared pieces of the connect_* scenes (thesis ch. 6): materials (connect_materials.hpp), vertex lookup, VTU
// frame output for ParaView, and a stepping loop with per-frame timing.
#include <anydim/connect.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include "connect_materials.hpp"
#include "harness.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace anydim::scenes {

/// The vertex at x (within 1e-9), or -1.
inline int vertex_at(const SimplicialComplex& c, const Vec3& x, double tol = 1e-9) {
  for (int v = 0; v < c.vertex_count(); ++v)
    if ((c.position(v) - x).norm() < tol) return v;
  return -1;
}
/// The vertex nearest to x.
inline int nearest_vertex(const SimplicialComplex& c, const Vec3& x) {
  int best = 0;
  for (int v = 1; v < c.vertex_count(); ++v)
    if ((c.position(v) - x).norm() < (c.position(best) - x).norm()) best = v;
  return best;
}

/// Writes frame files <dir>/<name>_NNNN.vtu (positions from the DOF vector) when `every` > 0.
class FrameWriter {
public:
  FrameWriter(const bench::Args& args, std::string scene, int every) : every_(every) {
    if (every_ > 0) {
      dir_ = args.out / args.program;
      std::filesystem::create_directories(dir_);
    }
    scene_ = std::move(scene);
  }
  void write(const SimplicialComplex& mesh, const Eigen::VectorXd& q, int frame, bool force = false) {
    if (every_ <= 0 || (!force && frame % every_ != 0)) return;
    std::vector<Vec3> x(static_cast<std::size_t>(mesh.vertex_count()));
    for (int v = 0; v < mesh.vertex_count(); ++v)
      x[static_cast<std::size_t>(v)] = q.segment<3>(3 * v);
    char name[64];
    std::snprintf(name, sizeof name, "_%04d.vtu", frame);
    write_vtu((dir_ / (scene_ + name)).string(), mesh, {}, x);
    ++written_;
  }
  [[nodiscard]] int written() const { return written_; }

private:
  std::filesystem::path dir_;
  std::string scene_;
  int every_ = 0;
  int written_ = 0;
};

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace anydim::scenes
