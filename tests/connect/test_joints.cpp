// Connections built from tagged meshes, simulated by the unchanged integrator:
//   - with every connection energy off the conforming mesh is a ball joint (point) and a hinge
//     (curve), with them on the joint holds (§5.1 "ball-joint behavior in the absence of additional
//     forces", §5.2 "hinge-like behavior by default");
//   - a point connection's restoring torque does not change when the incident simplices are refined
//     (§5.1.1 remark: the energy is concentrated at the point);
//   - a rod-rod junction with the default (rod-like) stiffness bends like the rod's own DER joint;
//   - a mixed scene with every connection type is at rest in its rest state and its connection
//     energy is invariant under rigid motions.
#include "support.hpp"

#include <anydim/connect.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include <anydim/integrate.hpp>
#include <anydim/mesh.hpp>

#include <string>

using namespace anydim;
using namespace anydim::test;

namespace {
Material material(double young, double density, double thickness = 1e-2, double radius = 5e-3) {
  Material m;
  m.young = young;
  m.density = density;
  m.thickness = thickness;
  m.rod_radii = {radius, radius};
  return m;
}
GenerateOptions gen(const Material& m) {
  return {m, true};
}

int vertex_at(const SimplicialComplex& c, const Vec3& x) {
  for (int v = 0; v < c.vertex_count(); ++v)
    if ((c.position(v) - x).norm() < 1e-9) return v;
  FAIL("no vertex at " << x.transpose());
  return -1;
}
} // namespace

TEST_CASE("energies off: a rod on a shell swings as a ball joint, a shell flap on a rod as a hinge; on: they "
          "hold") {
  SUBCASE("point connection: ball joint") {
    // a held vertical shell in the plane x = 0 and a horizontal rod sticking out of its centre
    auto mesh = make_rectangle_shell(1, 1, 2, 2, gen(material(1e6, 100)));
    transform_vertices(mesh, [](const Vec3& x) { return Vec3(0.0, x.x() - 0.5, x.y() - 0.5); });
    merge_into(mesh, make_polyline_rod({Vec3::Zero(), Vec3(0.5, 0, 0)}, false, gen(material(1e7, 1000))),
               1e-9);
    for (bool on : {false, true}) {
      ConnectionList list = classify_connections(mesh);
      REQUIRE(list.count(ConnectionType::point, "rod-shell") == 1);
      auto& s = list.connections[0].settings;
      s.twist = s.bending = on;
      s.twist_stiffness = s.bending_stiffness = 20.0;
      auto cm = build_connected_model(mesh, list);
      IntegratorOptions o;
      o.dt = 0.01;
      o.mass_damping = 3.0;
      ImplicitEuler sim(cm.model, o);
      const int tip = vertex_at(mesh, Vec3(0.5, 0, 0));
      for (int v = 0; v < mesh.vertex_count(); ++v)
        if (v != tip) sim.pin_vertex(v);
      for (int k = 0; k < 300; ++k)
        sim.step();
      const double z = sim.position(tip).z();
      MESSAGE("connection " << std::string(on ? "on" : "off") << ": rod tip at z = " << z);
      // off: hanging straight down (length 0.5 up to the rod's stretch under its weight, < 1%);
      // on: droop angle m g L / (2 k_b) ~ 5e-3 rad, tip drop ~ 2.5 mm
      if (on)
        CHECK(std::abs(z) < 0.01);
      else
        CHECK(z < -0.49);
    }
  }
  SUBCASE("curve connection: hinge") {
    // a rod edge (held, its material angle held) and a shell flap hanging from it
    SimplicialComplex mesh;
    const int a = mesh.add_vertex(Vec3::Zero()), b = mesh.add_vertex(Vec3::UnitX()),
              c = mesh.add_vertex(Vec3(0.5, 0.8, 0));
    const int ms = mesh.add_material(material(1e6, 100)), mr = mesh.add_material(material(1e7, 1000));
    mesh.tag<2>(mesh.add<2>({a, b, c}), ms);
    mesh.tag<1>(Edge{a, b}, mr);
    for (bool on : {false, true}) {
      ConnectionList list = classify_connections(mesh);
      REQUIRE(list.count(ConnectionType::curve, "rod-shell") == 1);
      list.connections[0].settings.bending = on;
      list.connections[0].settings.curve_stiffness = 50.0;
      auto cm = build_connected_model(mesh, list);
      IntegratorOptions o;
      o.dt = 0.01;
      o.mass_damping = 3.0;
      ImplicitEuler sim(cm.model, o);
      sim.pin_vertex(a);
      sim.pin_vertex(b);
      sim.pin_angle(0);
      for (int k = 0; k < 300; ++k)
        sim.step();
      const double z = sim.position(c).z();
      MESSAGE("curve connection " << std::string(on ? "on" : "off") << ": flap vertex at z = " << z);
      // off: the flap hangs (height 0.8). On: equilibrium of the lumped weight (M/3) g at the flap
      // vertex, lever h cos(delta), against the connection's k |e| delta: z = -h sin(delta). 5 %
      // covers the membrane's stretch and the residual damped motion after 3 s.
      if (on) {
        const double h = 0.8, M = 0.5 * 1.0 * h * 1e-2 * 100, k = 50.0;
        double delta = 0.0;
        for (int it = 0; it < 50; ++it)
          delta = (M / 3) * 9.81 * h * std::cos(delta) / k;
        const double predicted = -h * std::sin(delta);
        MESSAGE("predicted z = " << predicted);
        CHECK(std::abs(z - predicted) < 0.05 * std::abs(predicted));
      } else {
        CHECK(z < -0.79);
      }
    }
  }
}

TEST_CASE(
    "a point connection's restoring torque does not change under refinement of the incident simplices") {
  // Rotate the rod rigidly about the joint by alpha (bending) or turn its material angle (twist), and
  // measure the torque dE/dalpha from the model's gradient. The point energy carries no length, area
  // or volume factor, so refining the shell / solid (2, 4, 8 cells per side: element sizes 4x apart)
  // must leave it unchanged; 2 % is the bound (a size factor would show up as 100 % - 700 %).
  const double alpha = 0.2;
  for (int model = 2; model <= 3; ++model)
    for (int where = 0; where < 2; ++where) { // 0: interior surface vertex, 1: boundary / corner vertex
      std::vector<double> bend, twist;
      for (int n : {2, 4, 8}) {
        SimplicialComplex mesh = model == 2 ? make_rectangle_shell(1, 1, n, n, gen(material(1e6, 100)))
                                            : make_box_solid(Vec3::Zero(), Vec3(1, 1, 0.5), {n, n, 2},
                                                             BoxSplit::six, gen(material(1e5, 100)));
        const Vec3 p =
            where == 0 ? Vec3(0.5, 0.5, model == 2 ? 0.0 : 0.5) : Vec3(0, 0, model == 2 ? 0.0 : 0.5);
        merge_into(mesh,
                   make_polyline_rod({p, Vec3(p + Vec3(0.1, 0.05, 0.3))}, false, gen(material(1e7, 1000))),
                   1e-9);
        ConnectionList list = classify_connections(mesh);
        REQUIRE(list.connections.size() == 1);
        list.connections[0].settings.twist_stiffness = 1.5;
        list.connections[0].settings.bending_stiffness = 2.5;
        auto cm = build_connected_model(mesh, list);
        const int tip = mesh.vertex_count() - 1;
        Eigen::VectorXd q = cm.model.initial_dofs();
        // pure bending: about the binormal of the connection's two rest axes (no twist by parallel
        // transport); pure twist: the rod's material angle (the rod is the B side: no bending)
        Vec3 axis = Vec3::Zero();
        cm.for_each_connection([&](const auto& t) {
          if (t.size() == 0) return;
          const auto f = t.frames(0, cm.model.configuration(q));
          axis = f[0][2].cross(f[1][2]).normalized();
        });
        REQUIRE(axis.norm() > 0.5);
        q.segment<3>(3 * tip) = p + rotation(axis, alpha) * (q.segment<3>(3 * tip) - p);
        Eigen::VectorXd g = cm.model.gradient(q);
        // torque about the joint = - dE/dalpha = - g_tip . (axis x (x_tip - p)); stretching is zero
        // for a rigid rotation
        bend.push_back(g.segment<3>(3 * tip).dot(axis.cross(q.segment<3>(3 * tip) - p)));
        q = cm.model.initial_dofs();
        q[cm.model.layout().angle(0)] += alpha;
        g = cm.model.gradient(q);
        twist.push_back(std::abs(g[cm.model.layout().angle(0)]));
      }
      for (std::size_t k = 1; k < bend.size(); ++k) {
        CHECK(std::abs(bend[k] / bend[0] - 1.0) < 0.02);
        CHECK(std::abs(twist[k] / twist[0] - 1.0) < 0.02);
      }
      // and it is the connection's own stiffness: E = 1/2 k alpha^2 exactly (round-off 1e-9)
      CHECK(std::abs(bend[0] - 2.5 * alpha) < 1e-9);
      CHECK(std::abs(twist[0] - 1.5 * alpha) < 1e-9);
    }
}

TEST_CASE("a rod-rod junction with the default stiffness bends like the rod's own joint") {
  // cantilever of 20 edges; the second half has its own (identical) material, so the chain is cut in
  // the middle and joined by a rod-rod point connection with k_b = EI / l, k_t = GJ / l. Small tip
  // load: the tip deflection matches the uncut rod to the difference between the DER curvature
  // 2 tan(phi/2) and the connection's angle phi, O(phi^2) ~ 1e-6 here (bound 1e-3).
  const int n = 20;
  const double h = 0.05;
  auto run = [&](bool cut) {
    std::vector<Vec3> p1, p2;
    for (int k = 0; k <= n / 2; ++k)
      p1.emplace_back(k * h, 0, 0);
    for (int k = n / 2; k <= n; ++k)
      p2.emplace_back(k * h, 0, 0);
    Material m = material(1e7, 1000);
    SimplicialComplex mesh = make_polyline_rod(p1, false, gen(m));
    if (cut) {
      merge_into(mesh, make_polyline_rod(p2, false, gen(m)), 1e-9);
    } else {
      std::vector<Vec3> all = p1;
      all.insert(all.end(), p2.begin() + 1, p2.end());
      mesh = make_polyline_rod(all, false, gen(m));
    }
    auto cm = build_connected_model(mesh);
    CHECK(static_cast<int>(cm.connections.connections.size()) == (cut ? 1 : 0));
    IntegratorOptions o;
    o.gravity = Vec3::Zero();
    o.newton_tolerance = 1e-10;
    ImplicitEuler sim(cm.model, o);
    sim.pin_vertex(vertex_at(mesh, Vec3(0, 0, 0)));
    sim.pin_vertex(vertex_at(mesh, Vec3(h, 0, 0)));
    sim.pin_angle(0);
    Eigen::VectorXd f = Eigen::VectorXd::Zero(cm.model.layout().size());
    const int tip = vertex_at(mesh, Vec3(n * h, 0, 0));
    f[3 * tip + 2] = -1e-4;
    f[cm.model.layout().angle(cm.model.layout().angles - 1)] = 1e-6; // a small end torque: twist too
    sim.set_external_force(f);
    sim.solve_static();
    return std::pair<double, double>{sim.position(tip).z(),
                                     sim.dofs()[cm.model.layout().angle(cm.model.layout().angles - 1)]};
  };
  const auto whole = run(false), cut = run(true);
  MESSAGE("tip deflection: uncut " << whole.first << ", cut " << cut.first << "; end twist: " << whole.second
                                   << " vs " << cut.second);
  CHECK(whole.first < -1e-4);
  CHECK(std::abs(cut.first / whole.first - 1.0) < 1e-3);
  CHECK(std::abs(cut.second / whole.second - 1.0) < 1e-3);
}

TEST_CASE("a mixed scene with every connection type: at rest in its rest state, rigid-motion invariant") {
  // solid box + shell fin on a surface curve (shell-solid C) + rod along a box edge (rod-solid C) +
  // rod at a corner (rod-solid P) + shell sheet at a corner (shell-solid P) + rod along the sheet's
  // boundary (rod-shell C) + rod at the sheet's far corner (rod-shell P) + a second box at a corner
  // (solid-solid P) + a rod junction (rod-rod P) + a shell skin on a face (shell-solid S)
  SimplicialComplex mesh =
      make_box_solid(Vec3::Zero(), Vec3::Ones(), {2, 2, 2}, BoxSplit::six, gen(material(1e5, 100)));
  auto fin = make_rectangle_shell(1, 0.5, 2, 1, gen(material(1e6, 100)));
  transform_vertices(fin, [](const Vec3& x) { return Vec3(x.x(), 0.5, 1.0 + x.y()); });
  merge_into(mesh, fin, 1e-9);
  merge_into(mesh, make_polyline_rod({{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}}, false, gen(material(1e7, 1000))),
             1e-9);
  merge_into(
      mesh,
      make_polyline_rod({{0, 1, 0}, {-0.3, 1.3, -0.3}, {-0.6, 1.5, -0.5}}, false, gen(material(1e7, 1000))),
      1e-9);
  merge_into(mesh, make_polyline_rod({{-0.3, 1.3, -0.3}, {-0.3, 1.6, 0.0}}, false, gen(material(1e7, 1000))),
             1e-9);
  auto sheet = make_rectangle_shell(0.6, 0.6, 2, 2, gen(material(1e6, 100)));
  transform_vertices(sheet, [](const Vec3& x) { return Vec3(1.0 + x.x(), 1.0 + x.y(), 1.0); });
  merge_into(mesh, sheet, 1e-9);
  merge_into(mesh, make_polyline_rod({{1.6, 1.6, 1.0}, {1.9, 1.9, 1.2}}, false, gen(material(1e7, 1000))),
             1e-9);
  {
    const int m = mesh.add_material(material(1e7, 1000));
    mesh.tag<1>(Edge{vertex_at(mesh, Vec3(1.0, 1.6, 1.0)), vertex_at(mesh, Vec3(1.3, 1.6, 1.0))}, m);
    mesh.tag<1>(Edge{vertex_at(mesh, Vec3(1.3, 1.6, 1.0)), vertex_at(mesh, Vec3(1.6, 1.6, 1.0))}, m);
  }
  merge_into(
      mesh, make_box_solid(Vec3(1, -1, -1), Vec3(2, 0, 0), {1, 1, 1}, BoxSplit::six, gen(material(1e5, 100))),
      1e-9);
  {
    const int m = mesh.add_material(material(1e6, 100));
    for (int f : boundary_faces<3>(mesh))
      if ([&] {
            for (int v : mesh.simplex<2>(f))
              if (std::abs(mesh.position(v).x()) > 1e-12 || mesh.position(v).y() > 1.0 + 1e-12 ||
                  mesh.position(v).z() > 1.0 + 1e-12)
                return false;
            return true;
          }())
        mesh.tag<2>(f, m); // the x = 0 face of the first box
  }
  ConnectionList list = classify_connections(mesh);
  MESSAGE(list.describe());
  CHECK(list.count(ConnectionType::curve, "shell-solid") == 1);
  CHECK(list.count(ConnectionType::curve, "rod-solid") == 1);
  CHECK(list.count(ConnectionType::point, "rod-solid") == 1);
  CHECK(list.count(ConnectionType::point, "shell-solid") == 1);
  CHECK(list.count(ConnectionType::curve, "rod-shell") == 1);
  CHECK(list.count(ConnectionType::point, "rod-shell") == 1);
  CHECK(list.count(ConnectionType::point, "solid-solid") == 1);
  CHECK(list.count(ConnectionType::point, "rod-rod") == 2); // the junction (valence 3): a star of 2
  CHECK(list.count(ConnectionType::surface) == 1);
  for (auto& cn : list.connections)
    cn.settings.twist_stiffness = cn.settings.bending_stiffness = 1.0;
  auto cm = build_connected_model(mesh, list);
  const Eigen::VectorXd q0 = cm.model.initial_dofs();
  // rest state: every connection energy is zero and so is its gradient (rest angles = rest state)
  double e_rest = 0.0;
  std::size_t stencils = 0;
  cm.for_each_connection([&](const auto& t) {
    using T = std::decay_t<decltype(t)>;
    const Configuration c = cm.model.configuration(q0);
    for (std::size_t i = 0; i < t.size(); ++i) {
      LocalEnergy<T::stencil_dofs> e;
      REQUIRE(t.evaluate(i, c, EvalRequest{EvalOrder::gradient, HessianProjection::none}, e));
      e_rest += e.value;
      CHECK(e.gradient.norm() < 1e-10); // round-off of the rest frames
      ++stencils;
    }
  });
  CHECK(e_rest < 1e-20);
  CHECK(stencils >= 10);
  // deformed state and a rigid motion of it (positions and rod frames)
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-0.05, 0.05);
  Eigen::VectorXd q = q0;
  for (int k = 0; k < q.size(); ++k)
    q[k] += U(rng);
  auto connection_energy = [&](const Eigen::VectorXd& x) {
    double e = 0.0;
    cm.for_each_connection([&](const auto& t) {
      using T = std::decay_t<decltype(t)>;
      const Configuration c = cm.model.configuration(x);
      for (std::size_t i = 0; i < t.size(); ++i) {
        LocalEnergy<T::stencil_dofs> le;
        REQUIRE(t.evaluate(i, c, EvalRequest{EvalOrder::value, HessianProjection::none}, le));
        e += le.value;
      }
    });
    return e;
  };
  const double e = connection_energy(q);
  const Mat3 R = random_rotation(rng);
  Eigen::VectorXd qr = q;
  for (int v = 0; v < cm.model.layout().vertices; ++v)
    qr.segment<3>(3 * v) = R * q.segment<3>(3 * v) + Vec3(0.3, 1.0, -2.0);
  cm.model.frames().rotate(R);
  const double er = connection_energy(qr);
  MESSAGE("connection energy " << e << ", after a rigid motion " << er);
  CHECK(e > 1e-6);
  CHECK(std::abs(er - e) < 1e-10 * e); // round-off
}
