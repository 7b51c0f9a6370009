// The side options of the builder (thesis §5.1.3, Fig. 5.5 and 5.7), each on a rod standing on a
// shell's interior vertex or on a solid's top-surface vertex:
//   - InteriorEdges::every: one duplicate twisting energy per incident ring edge with k / valence
//     (removes the dependence on the one projected edge): valence stencils whose energies add up to
//     exactly those of a single stencil for a rigid twist / bend of the rod;
//   - SolidVertexFrame::surface_one_ring: the solid's exterior one-ring plays the shell interior
//     vertex (a vertex-normal side in place of the penetrated tet), axis = the surface normal;
//   - TwistingAxis::rod (Fig. 5.7): the shell / solid frame is built from the rod's axis, so the two
//     rest axes coincide (near-parallel frames: d = d_bar = n3).
// In every variant the rest state has zero energy and gradient, a rod twist by alpha costs exactly
// 1/2 k_t alpha^2 and a rigid rod rotation by alpha about an axis normal to both twisting axes
// exactly 1/2 k_b alpha^2 (round-off bound 1e-10 relative: a few dozen flops on O(1) numbers).
#include "support.hpp"

#include <anydim/connect.hpp>
#include <anydim/mesh.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include <string>

using namespace anydim;
using namespace anydim::test;

namespace {
Material plain_material(double young, double density) {
  Material m;
  m.young = young;
  m.density = density;
  m.thickness = 1e-2;
  m.rod_radii = {5e-3, 5e-3};
  return m;
}

struct Probe {
  std::size_t stencils = 0;
  std::string side_a;       // kind of side A of the (only) non-empty term
  Frame<double> fa{}, fb{}; // the first stencil's frames at rest
  double e_rest = 0.0, g_rest = 0.0;
  double e_twist = 0.0, e_bend = 0.0;
};

/// Rod of one edge from p along `dir` merged into `mesh`, one connection with k_t = 1.5, k_b = 2.5.
Probe probe(SimplicialComplex mesh, const Vec3& p, const Vec3& dir, const ConnectionBuildOptions& opt,
            double alpha) {
  merge_into(mesh, make_polyline_rod({p, Vec3(p + dir)}, false, {plain_material(1e7, 1000), true}), 1e-9);
  ConnectionList list = classify_connections(mesh);
  REQUIRE(list.connections.size() == 1);
  list.connections[0].settings.twist_stiffness = 1.5;
  list.connections[0].settings.bending_stiffness = 2.5;
  auto cm = build_connected_model(mesh, list, opt);
  const int tip = mesh.vertex_count() - 1;
  const Eigen::VectorXd q0 = cm.model.initial_dofs();
  Probe r;
  auto energy = [&](const Eigen::VectorXd& q, double* gnorm) {
    double e = 0.0;
    cm.for_each_connection([&](const auto& t) {
      using T = std::decay_t<decltype(t)>;
      const Configuration c = cm.model.configuration(q);
      for (std::size_t i = 0; i < t.size(); ++i) {
        LocalEnergy<T::stencil_dofs> le;
        REQUIRE(t.evaluate(i, c, EvalRequest{EvalOrder::gradient, HessianProjection::none}, le));
        e += le.value;
        if (gnorm) *gnorm = std::max(*gnorm, le.gradient.norm());
      }
    });
    return e;
  };
  cm.for_each_connection([&](const auto& t) {
    using T = std::decay_t<decltype(t)>;
    if (t.size() == 0) return;
    r.stencils += t.size();
    r.side_a = T::side_a::kind;
    const auto f = t.frames(0, cm.model.configuration(q0));
    r.fa = f[0];
    r.fb = f[1];
  });
  r.e_rest = energy(q0, &r.g_rest);
  Eigen::VectorXd q = q0;
  q[cm.model.layout().angle(0)] += alpha;
  r.e_twist = energy(q, nullptr);
  // bending axis: normal to both twisting axes (any normal of the rod axis when they coincide)
  Vec3 axis = r.fa[2].cross(r.fb[2]);
  axis = axis.norm() > 1e-6 ? Vec3(axis.normalized()) : any_perpendicular(r.fb[2]);
  q = q0;
  q.segment<3>(3 * tip) = p + rotation(axis, alpha) * (q0.segment<3>(3 * tip) - p);
  r.e_bend = energy(q, nullptr);
  return r;
}

void check_energies(const Probe& r, double alpha) {
  INFO("side A " << r.side_a << ", " << r.stencils << " stencils");
  CHECK(r.e_rest < 1e-20);
  CHECK(r.g_rest < 1e-10);
  CHECK(std::abs(r.e_twist - 0.5 * 1.5 * alpha * alpha) < 1e-10 * r.e_twist);
  CHECK(std::abs(r.e_bend - 0.5 * 2.5 * alpha * alpha) < 1e-10 * r.e_bend);
}
} // namespace

TEST_CASE("shell interior vertex: one projected edge or one duplicate energy per ring edge (k / valence)") {
  const SimplicialComplex shell = make_rectangle_shell(1, 1, 2, 2, {plain_material(1e6, 100), true});
  const Vec3 p(0.5, 0.5, 0.0);
  int centre = -1;
  for (int v = 0; v < shell.vertex_count(); ++v)
    if ((shell.position(v) - p).norm() < 1e-12) centre = v;
  REQUIRE(centre >= 0);
  const auto valence = shell.cofaces<0, 1>(centre).size();
  const double alpha = 0.3;
  const Vec3 dir(0.1, 0.05, 0.3); // tilted: the rest axes differ by ~20 degrees
  ConnectionBuildOptions one, every;
  every.interior_edges = InteriorEdges::every;
  const Probe a = probe(shell, p, dir, one, alpha), b = probe(shell, p, dir, every, alpha);
  CHECK(a.stencils == 1);
  CHECK(b.stencils == valence);
  CHECK(a.side_a == std::string(ShellInteriorSide::kind));
  CHECK(b.side_a == std::string(ShellInteriorSide::kind));
  // m3 is the vertex normal (the plate's normal, up to orientation) in both
  CHECK(std::abs(std::abs(a.fa[2].z()) - 1.0) < 1e-12);
  CHECK(std::abs(std::abs(b.fa[2].z()) - 1.0) < 1e-12);
  check_energies(a, alpha);
  check_energies(b, alpha);
}

TEST_CASE("solid surface vertex: penetrated tet or surface one-ring; twisting axis of Fig. 5.7") {
  const SimplicialComplex box = make_box_solid(Vec3::Zero(), Vec3(1, 1, 0.5), {2, 2, 2}, BoxSplit::six,
                                               {plain_material(1e5, 100), true});
  const Vec3 p(0.5, 0.5, 0.5), dir(0.1, 0.05, 0.3);
  const double alpha = 0.3;
  ConnectionBuildOptions tet, ring, rod_axis;
  ring.solid_vertex = SolidVertexFrame::surface_one_ring;
  rod_axis.twisting_axis = TwistingAxis::rod;
  const Probe a = probe(box, p, dir, tet, alpha), b = probe(box, p, dir, ring, alpha),
              c = probe(box, p, dir, rod_axis, alpha);
  CHECK(a.side_a == std::string(SolidTetSide::kind));
  CHECK(b.side_a == std::string(ShellInteriorSide::kind));
  CHECK(c.side_a == std::string(SolidTetSide::kind));
  CHECK(a.stencils == 1);
  CHECK(b.stencils == 1);
  // own axis: the surface normal of the top face (z), rest axes ~20 degrees apart from the rod's
  CHECK(std::abs(std::abs(a.fa[2].z()) - 1.0) < 1e-12);
  CHECK(std::abs(std::abs(b.fa[2].z()) - 1.0) < 1e-12);
  CHECK(std::abs(a.fa[2].dot(a.fb[2])) < 0.99);
  // rod axis (Fig. 5.7): both frames share the twisting axis at rest
  CHECK(std::abs(std::abs(c.fa[2].dot(c.fb[2])) - 1.0) < 1e-12);
  check_energies(a, alpha);
  check_energies(b, alpha);
  check_energies(c, alpha);
}

TEST_CASE("shell interior vertex with the rod's twisting axis (Fig. 5.7)") {
  const SimplicialComplex shell = make_rectangle_shell(1, 1, 2, 2, {plain_material(1e6, 100), true});
  const Vec3 p(0.5, 0.5, 0.0), dir(0.1, 0.05, 0.3);
  const double alpha = 0.3;
  ConnectionBuildOptions o;
  o.twisting_axis = TwistingAxis::rod;
  const Probe r = probe(shell, p, dir, o, alpha);
  CHECK(r.stencils == 1);
  CHECK(std::abs(std::abs(r.fa[2].dot(r.fb[2])) - 1.0) < 1e-12);
  CHECK(std::abs(std::abs(r.fa[2].dot(dir.normalized())) - 1.0) < 1e-12);
  check_energies(r, alpha);
}

// Connection kinds chosen at compile time (connect/connection_kinds.hpp): a model holding only the
// kind its mesh needs gives the same connection energies as the default model (the same stencils,
// evaluated by the same term type: equal to round-off, 1e-12 relative), and a model whose kinds
// exclude the mesh's connection is a typed error naming the connection and its side kinds.
TEST_CASE("connection kinds: a hand-picked kind list builds the same energies; an excluded kind is an "
          "input_error") {
  using RodShell = ModelParts<RodStretch, StVK<2>, none>;
  SimplicialComplex mesh = make_rectangle_shell(1, 1, 2, 2, {plain_material(1e6, 100), true});
  merge_into(
      mesh,
      make_polyline_rod({Vec3(0.5, 0.5, 0), Vec3(0.6, 0.55, 0.3)}, false, {plain_material(1e7, 1000), true}),
      1e-9);
  ConnectionList list = classify_connections(mesh);
  REQUIRE(list.connections.size() == 1);
  list.connections[0].settings.twist_stiffness = 1.5;
  list.connections[0].settings.bending_stiffness = 2.5;
  using Only = ConnectionKinds<PointKind<ShellInteriorSide, RodVertexSide>>;
  auto all = build_connected_model<RodShell>(mesh, list);
  auto only = build_connected_model<RodShell, IncrementalI, Only>(mesh, list);
  static_assert(std::tuple_size_v<typename decltype(all.model)::terms_type> == 4 + 11);
  static_assert(std::tuple_size_v<typename decltype(only.model)::terms_type> == 4 + 1);
  CHECK(only.connection_stencils() == 1);
  CHECK(all.connection_stencils() == 1);
  Eigen::VectorXd q = all.model.initial_dofs();
  q[all.model.layout().angle(0)] += 0.3;
  q.segment<3>(3 * (mesh.vertex_count() - 1)) += Vec3(0.02, -0.01, 0.0);
  const double e_all = all.model.energy(q), e_only = only.model.energy(q);
  CHECK(e_all > 0.0);
  CHECK(std::abs(e_all - e_only) <= 1e-12 * e_all);
  using Wrong = ConnectionKinds<PointKind<ShellBoundarySide, RodVertexSide>>;
  try {
    (void)build_connected_model<RodShell, IncrementalI, Wrong>(mesh, list);
    FAIL("an excluded kind was built");
  } catch (const input_error& e) {
    const std::string what = e.what();
    CHECK(what.find("connection 0") != std::string::npos);
    CHECK(what.find("ShellInteriorSide") != std::string::npos);
    CHECK(what.find("RodVertexSide") != std::string::npos);
  }
  // hard connections too: the constraint terms are those of the model's kinds (one here), and an
  // excluded kind's hard connection is the same typed error
  list.connections[0].settings.hard = true;
  auto only_hard = build_connected_model<RodShell, IncrementalI, Only>(mesh, list);
  static_assert(std::tuple_size_v<typename decltype(only_hard)::hard_type> == 1);
  CHECK(constraint_rows(only_hard.hard) == 3);
  CHECK(only_hard.connection_stencils() == 0);
  try {
    (void)build_connected_model<RodShell, IncrementalI, Wrong>(mesh, list);
    FAIL("an excluded kind's hard connection was built");
  } catch (const input_error& e) {
    const std::string what = e.what();
    CHECK(what.find("hard connection 0") != std::string::npos);
    CHECK(what.find("ShellInteriorSide") != std::string::npos);
  }
}
