#pragma once
// A whole scene file read into a SceneSpec: the welded mesh with its tags, the classified connections
// with the file's overrides, boundary conditions (fixed sets, keyframed rigid scripts), integrator,
// ground, contact and output options, and the checks that state what the scene must show. Every key,
// unit and default is in docs/scene_format.md (JSON Schema: docs/scene_format.schema.json); every
// value is checked where it is read and a bad one is a scene_error naming its JSON pointer.
//
//   nlohmann::json j = parse_json_file(path);
//   apply_variant(j, "uncoupled");           // the file's "variants" entry: JSON-pointer patches
//   apply_set(j, "/simulation/dt=0.005");    // a command-line override
//   SceneSpec s = read_scene(j, base_dir);   // base_dir: where relative mesh paths start
//
// Top-level keys: name, description, materials, meshes, weld_tolerance (scene/meshes.hpp), tags,
// connections, fixed, scripts, simulation, ground, contact, output, checks, variants.
// Requires anydim::json (ANYDIM_HAS_JSON).
#include <anydim/connect/build.hpp>
#include <anydim/connect/classify.hpp>
#include <anydim/contact/response.hpp>
#include <anydim/integrate/implicit_euler.hpp>
#include <anydim/scene/json_node.hpp>
#include <anydim/scene/meshes.hpp>
#include <anydim/scene/selection.hpp>

#include <algorithm>
#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#if defined(ANYDIM_HAS_JSON)
namespace anydim {

/// One keyframe of a rigid script: the pose x -> R (x0 - pivot) + pivot + translate at `time`.
struct RigidKeyframe {
  double time = 0.0;
  Vec3 translate = Vec3::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

/// Keyframed rigid motion of a vertex set (scripted, kinematic vertices). Between keyframes the
/// translation is interpolated linearly or with the C1 smoothstep s = 3u^2 - 2u^3 of the local
/// parameter u, the rotation by slerp with the same s; before the first keyframe the pose is the
/// first keyframe's (an implicit identity keyframe at t = 0 when the first is later), after the last
/// it holds.
struct RigidScript {
  std::vector<int> vertices;
  Vec3 pivot = Vec3::Zero();
  bool smooth = false;
  std::vector<RigidKeyframe> keys;

  [[nodiscard]] Vec3 position(const Vec3& x0, double t) const {
    const auto& k = keys;
    std::size_t i = 0;
    while (i + 1 < k.size() && k[i + 1].time <= t)
      ++i;
    if (i + 1 >= k.size() || t <= k[i].time) {
      const RigidKeyframe& f = t <= k.front().time ? k.front() : k[i];
      return f.rotation * (x0 - pivot) + pivot + f.translate;
    }
    double s = (t - k[i].time) / (k[i + 1].time - k[i].time);
    if (smooth) s = s * s * (3.0 - 2.0 * s);
    const Vec3 tr = (1.0 - s) * k[i].translate + s * k[i + 1].translate;
    return k[i].rotation.slerp(s, k[i + 1].rotation) * (x0 - pivot) + pivot + tr;
  }
};

/// A scripted material angle: every rod edge with both vertices in `vertices` gets theta(t) =
/// theta_0 + angle(t), angle interpolated between keyframes (time, radians) like RigidScript.
struct TwistScript {
  std::vector<int> vertices;
  bool smooth = false;
  std::vector<std::pair<double, double>> keys; // (time, angle [rad]), an implicit (0, 0) first

  [[nodiscard]] double angle(double t) const {
    std::size_t i = 0;
    while (i + 1 < keys.size() && keys[i + 1].first <= t)
      ++i;
    if (i + 1 >= keys.size() || t <= keys[i].first)
      return t <= keys.front().first ? keys.front().second : keys[i].second;
    double s = (t - keys[i].first) / (keys[i + 1].first - keys[i].first);
    if (smooth) s = s * s * (3.0 - 2.0 * s);
    return (1.0 - s) * keys[i].second + s * keys[i + 1].second;
  }
};

/// What the scene must show: a quantity of a vertex set or of the run, compared at the end of the
/// run (or over every frame) against bounds; `reason` says why the bound is what it is.
struct SceneCheck {
  enum class Quantity { centroid, displacement, extent, minimum, maximum, max_speed, turn, result };
  enum class Over { end, all_frames, maximum, minimum }; // all_frames: the worst frame for the bounds
  std::string name, reason;
  Quantity quantity = Quantity::centroid;
  std::vector<int> vertices; // centroid / displacement / extent
  int component = 2;         // 0, 1, 2 = x, y, z; 3 = norm
  std::string result;        // Quantity::result: a key of the run's results
  Over over = Over::end;
  std::optional<double> min, max;
  bool relative = false;       // bounds are relative to the quantity's value at the start
  std::optional<int> at_frame; // sample after this frame instead of at the end
  // Quantity::turn: the unwrapped angle [deg] about `axis` of the vector from vertex `from` to `to`
  int from = -1, to = -1;
  Vec3 axis = Vec3::UnitX();
  int ref_from = -1, ref_to = -1; // "relative_to": the angle of ref_from -> ref_to is subtracted
};

struct SceneOutput {
  int every = 1; // VTU frame every `every` frames (0: none)
  bool velocity = true, rod_frames = true;
};

/// Shell settings beside a mesh Material's constants, by material name (elastic/scene.hpp's
/// ShellMaterial fields of the same names).
struct ShellSettings {
  double bending_scale = 1.0;
  bool tension_field = false;
};

struct SceneSpec {
  std::string name, description;
  SceneMeshes meshes;
  ConnectionList connections;
  ConnectionBuildOptions build;
  IntegratorOptions integrator;
  int frames = 100, quick_frames = 10, steps_per_frame = 1;
  std::vector<int> fixed;
  std::vector<RigidScript> scripts;
  std::vector<TwistScript> twist_scripts;
  std::optional<contact::ContactOptions> contact;
  bool count_intersections = false; // exact intersection check of every frame (CGAL)
  SceneOutput output;
  std::vector<SceneCheck> checks;
  std::map<std::string, ShellSettings> shell_settings; // by material name (default: ShellSettings{})

  [[nodiscard]] const SimplicialComplex& mesh() const { return meshes.mesh; }
};

namespace detail {
/// A JSON pointer's parent and last token (for --set on a key that does not exist yet).
inline void set_pointer(nlohmann::json& j, const std::string& pointer, const nlohmann::json& value,
                        const std::string& where) {
  try {
    j[nlohmann::json::json_pointer(pointer)] = value;
  } catch (const nlohmann::json::exception& e) {
    throw scene_error(pointer, where + ": cannot set (" + e.what() + ")");
  }
}

inline double seconds_key(const JsonNode& n) {
  return n.non_negative();
}

/// The material table id of scene material `name` in c (added to the table when absent).
inline int material_id(SimplicialComplex& c, const Material& m) {
  const auto& t = c.material_table();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i].name == m.name && t[i].young == m.young && t[i].poisson == m.poisson &&
        t[i].density == m.density && t[i].thickness == m.thickness && t[i].rod_radii == m.rod_radii &&
        t[i].damping_mass == m.damping_mass && t[i].damping_stiffness == m.damping_stiffness)
      return static_cast<int>(i);
  return c.add_material(m);
}

/// Tags (or untags, "material": null) the K-simplices whose vertices all lie in `in` (with
/// boundary_only: only those on the boundary of the (K+1)-simplices, boundary_faces<K + 1>).
template <int K>
int retag(SimplicialComplex& c, const std::vector<char>& in, int m, bool boundary_only) {
  std::vector<int> candidates;
  if constexpr (K < 3) {
    if (boundary_only) candidates = boundary_faces<K + 1>(c);
  }
  if (!boundary_only) {
    candidates.resize(static_cast<std::size_t>(c.count<K>()));
    std::iota(candidates.begin(), candidates.end(), 0);
  }
  int n = 0;
  for (int id : candidates) {
    const auto s = c.simplex<K>(id);
    if (std::all_of(s.begin(), s.end(), [&](int v) { return in[static_cast<std::size_t>(v)] != 0; })) {
      c.tag<K>(id, m);
      ++n;
    }
  }
  return n;
}

inline void read_tags(const JsonNode& root, SceneMeshes& sm,
                      const std::map<std::string, Material>& materials) {
  const auto tags = root.optional("tags");
  if (!tags) return;
  for (const JsonNode& t : tags->elements()) {
    const std::vector<int> sel = read_selections(t["select"], sm);
    std::vector<char> in(static_cast<std::size_t>(sm.mesh.vertex_count()), 0);
    for (int v : sel)
      in[static_cast<std::size_t>(v)] = 1;
    const std::string model = t["model"].choice({"rod", "shell", "solid"});
    bool boundary_only = false;
    if (auto b = t.optional("boundary_only")) {
      boundary_only = b->boolean();
      if (boundary_only && model == "solid") b->fail("tets have no boundary to lie on");
    }
    int m = -1;
    const JsonNode mat = t["material"];
    if (!mat.json().is_null()) {
      const auto it = materials.find(mat.string());
      if (it == materials.end()) mat.fail("unknown material \"" + mat.string() + "\" (not in /materials)");
      m = material_id(sm.mesh, it->second);
    }
    const int n = model == "rod"     ? retag<1>(sm.mesh, in, m, boundary_only)
                  : model == "shell" ? retag<2>(sm.mesh, in, m, boundary_only)
                                     : retag<3>(sm.mesh, in, m, false);
    if (n == 0)
      t["select"].fail("contains no " +
                       std::string(model == "rod"     ? "edge"
                                   : model == "shell" ? "triangle"
                                                      : "tet") +
                       " of the mesh");
    t.finish();
  }
}

/// True when every vertex of every simplex of component mc is marked in `in`.
inline bool component_within(const SimplicialComplex& mesh, const MeshComponent& mc,
                             const std::vector<char>& in) {
  auto all_in = [&](const auto& simplex) {
    return std::all_of(simplex.begin(), simplex.end(),
                       [&](int v) { return in[static_cast<std::size_t>(v)] != 0; });
  };
  return std::all_of(mc.simplices.begin(), mc.simplices.end(), [&](int k) {
    return mc.model == Model::Rod     ? all_in(mesh.simplex<1>(k))
           : mc.model == Model::Shell ? all_in(mesh.simplex<2>(k))
                                      : all_in(mesh.simplex<3>(k));
  });
}

inline void read_connection_settings(const JsonNode& o, ConnectionSettings& s) {
  if (auto v = o.optional("twist_stiffness")) s.twist_stiffness = v->non_negative();
  if (auto v = o.optional("bending_stiffness")) s.bending_stiffness = v->non_negative();
  if (auto v = o.optional("stiffness"))
    s.twist_stiffness = s.bending_stiffness = s.curve_stiffness = v->non_negative();
  if (auto v = o.optional("curve_stiffness")) s.curve_stiffness = v->non_negative();
  if (auto v = o.optional("rest_angle")) s.rest_angle = v->number();
  if (auto v = o.optional("twist")) s.twist = v->boolean();
  if (auto v = o.optional("bending")) s.bending = v->boolean();
  if (auto v = o.optional("hard")) s.hard = v->boolean();
}

inline void read_connections(const JsonNode& root, SceneSpec& s) {
  const auto cn = root.optional("connections");
  ClassifyOptions classify;
  if (cn)
    if (auto v = cn->optional("rod_junctions"))
      classify.rod_junctions = v->choice({"through_host", "direct"}) == "direct" ? RodJunctions::direct
                                                                                 : RodJunctions::through_host;
  s.connections = classify_connections(s.meshes.mesh, classify);
  if (!cn) return;
  if (auto d = cn->optional("defaults")) {
    auto& df = s.build.defaults;
    if (auto v = d->optional("twist_stiffness")) df.twist_stiffness = v->non_negative();
    if (auto v = d->optional("bending_stiffness")) df.bending_stiffness = v->non_negative();
    if (auto v = d->optional("curve_stiffness")) df.curve_stiffness = v->non_negative();
    if (auto v = d->optional("rod_like_junctions")) df.rod_like_junctions = v->boolean();
    d->finish();
  }
  if (auto v = cn->optional("solid_vertex"))
    s.build.solid_vertex = v->choice({"penetrated_tet", "surface_one_ring"}) == "penetrated_tet"
                               ? SolidVertexFrame::penetrated_tet
                               : SolidVertexFrame::surface_one_ring;
  if (auto v = cn->optional("interior_edges"))
    s.build.interior_edges = v->choice({"one", "every"}) == "one" ? InteriorEdges::one : InteriorEdges::every;
  if (auto v = cn->optional("twisting_axis"))
    s.build.twisting_axis = v->choice({"own", "rod"}) == "own" ? TwistingAxis::own : TwistingAxis::rod;
  if (auto all = cn->optional("all")) { // settings for every connection, before the overrides
    ConnectionSettings checked;         // read once even without connections (a typo is an error)
    read_connection_settings(*all, checked);
    for (auto& c : s.connections.connections)
      read_connection_settings(*all, c.settings);
    all->finish();
  }
  if (auto ov = cn->optional("overrides")) {
    for (const JsonNode& o : ov->elements()) {
      std::optional<ConnectionType> type;
      if (auto t = o.optional("type"))
        type = t->choice({"point", "curve", "surface"}) == "point" ? ConnectionType::point
               : t->string() == "curve"                            ? ConnectionType::curve
                                                                   : ConnectionType::surface;
      std::optional<std::string> pair;
      if (auto p = o.optional("pair")) pair = p->string();
      std::optional<int> id;
      if (auto i = o.optional("id"))
        id = i->integer(0, std::max(0, static_cast<int>(s.connections.connections.size()) - 1));
      std::vector<char> in;
      if (auto sel = o.optional("select")) {
        in.assign(static_cast<std::size_t>(s.meshes.mesh.vertex_count()), 0);
        for (int v : read_selections(*sel, s.meshes))
          in[static_cast<std::size_t>(v)] = 1;
      }
      std::vector<char> component_in; // per component: every vertex of its simplices selected
      if (auto sel = o.optional("component")) {
        std::vector<char> vin(static_cast<std::size_t>(s.meshes.mesh.vertex_count()), 0);
        for (int v : read_selections(*sel, s.meshes))
          vin[static_cast<std::size_t>(v)] = 1;
        for (const MeshComponent& mc : s.connections.components.list)
          component_in.push_back(detail::component_within(s.meshes.mesh, mc, vin));
      }
      int matched = 0;
      for (auto& c : s.connections.connections) {
        if (type && c.type != *type) continue;
        if (pair && s.connections.pair_name(c) != *pair) continue;
        if (id && c.id != *id) continue;
        if (!in.empty() && std::none_of(c.vertices.begin(), c.vertices.end(),
                                        [&](int v) { return in[static_cast<std::size_t>(v)] != 0; }))
          continue;
        if (!component_in.empty() && !component_in[static_cast<std::size_t>(c.components[0])] &&
            !component_in[static_cast<std::size_t>(c.components[1])])
          continue;
        read_connection_settings(o, c.settings);
        ++matched;
      }
      if (matched == 0)
        o.fail("matches no connection of the mesh (" + std::to_string(s.connections.connections.size()) +
               " connections: " + std::to_string(s.connections.count(ConnectionType::point)) + " point, " +
               std::to_string(s.connections.count(ConnectionType::curve)) + " curve)");
      o.finish();
    }
  }
  cn->finish();
}

inline void read_simulation(const JsonNode& root, SceneSpec& s) {
  IntegratorOptions& o = s.integrator;
  if (auto sim = root.optional("simulation")) {
    if (auto v = sim->optional("dt")) o.dt = v->positive();
    if (auto v = sim->optional("frames")) s.frames = v->integer(1, 1 << 24);
    s.quick_frames = std::min(s.frames, 10);
    if (auto v = sim->optional("quick_frames")) s.quick_frames = v->integer(1, s.frames);
    if (auto v = sim->optional("steps_per_frame")) s.steps_per_frame = v->integer(1, 1 << 16);
    if (auto v = sim->optional("gravity")) o.gravity = v->vec3();
    if (auto v = sim->optional("mass_damping")) o.mass_damping = v->non_negative();
    if (auto v = sim->optional("stiffness_damping")) o.stiffness_damping = v->non_negative();
    if (auto v = sim->optional("newton_tolerance")) o.newton_tolerance = v->positive();
    if (auto v = sim->optional("max_newton_iterations")) o.max_newton_iterations = v->integer(1, 100000);
    if (auto v = sim->optional("adaptive_step_halving")) o.adaptive_step_halving = v->boolean();
    if (auto v = sim->optional("max_halvings")) o.max_halvings = v->integer(0, 30);
    if (auto v = sim->optional("exact_hessian_retry")) o.exact_hessian_retry = v->integer(0, 1000);
    if (auto v = sim->optional("reuse_factorization")) o.reuse_factorization = v->boolean();
    if (auto v = sim->optional("exact_hessian_first")) o.exact_hessian_first = v->boolean();
    if (auto v = sim->optional("projection")) {
      const std::string g = v->choice({"clamp", "absolute"});
      o.projection = g == "clamp" ? HessianProjection::clamp : HessianProjection::absolute;
    }
    if (auto v = sim->optional("initial_guess")) {
      const std::string g = v->choice({"previous", "velocity", "inertial"});
      o.initial_guess = g == "previous"   ? InitialGuess::previous
                        : g == "velocity" ? InitialGuess::velocity
                                          : InitialGuess::inertial;
    }
    if (auto v = sim->optional("linear_solver")) {
      const std::string g = v->choice({"cholmod", "ldlt", "cg"});
      o.linear_solver = g == "cholmod" ? LinearSolverKind::cholmod
                        : g == "ldlt"  ? LinearSolverKind::ldlt
                                       : LinearSolverKind::cg;
    }
    sim->finish();
  }
  if (auto g = root.optional("ground")) {
    GroundPlane p;
    if (auto v = g->optional("normal")) {
      p.normal = v->vec3();
      if (!(p.normal.norm() > 0)) v->fail("must be a non-zero vector");
      p.normal.normalize();
    }
    if (auto v = g->optional("height")) p.offset = v->number();
    if (auto v = g->optional("stiffness")) p.stiffness = v->positive();
    if (auto v = g->optional("friction")) p.friction = v->non_negative();
    if (auto v = g->optional("response"))
      p.response = v->choice({"penalty", "projection"}) == "penalty" ? GroundPlane::Response::penalty
                                                                     : GroundPlane::Response::projection;
    g->finish();
    o.ground = p;
  }
}

inline void read_contact(const JsonNode& root, SceneSpec& s) {
  const auto c = root.optional("contact");
  if (!c) return;
  const bool enabled = c->optional("enabled") ? (*c)["enabled"].boolean() : true; // the rest is still checked
  contact::ContactOptions o;
  if (auto v = c->optional("thickness")) o.thickness = v->positive();
  if (auto v = c->optional("friction")) o.friction = v->non_negative();
  if (auto v = c->optional("self_contact")) o.self_contact = v->boolean();
  if (auto v = c->optional("repulsion_stiffness")) o.repulsion_stiffness = v->non_negative();
  if (auto v = c->optional("ccd_iterations")) o.ccd_iterations = v->integer(0, 1000);
  if (auto v = c->optional("ignore_initial_intersections")) o.ignore_initial_intersections = v->boolean();
  if (auto v = c->optional("ignore_initial_proximity")) o.ignore_initial_proximity = v->boolean();
  if (auto v = c->optional("count_intersections")) s.count_intersections = v->boolean();
  if (auto ex = c->optional("exclude")) { // pairs of mesh names whose contact components never collide
    const auto comp = contact::primitives_from_complex(s.meshes.mesh);
    auto component_of = [&](const JsonNode& name) {
      const int i = s.meshes.find(name.string());
      if (i < 0) name.fail("no mesh named \"" + name.string() + "\"");
      const int v = s.meshes.vertices[static_cast<std::size_t>(i)].front();
      for (std::size_t p = 0; p < comp.points.size(); ++p)
        if (comp.points[p] == v) return comp.point_component[p];
      name.fail("mesh \"" + name.string() + "\" has no collision primitive");
    };
    for (const JsonNode& p : ex->elements()) {
      p.require_array();
      if (p.size() != 2) p.fail("must be a pair of mesh names");
      const int a = component_of(p.at(0)), b = component_of(p.at(1));
      if (a == b) p.fail("both meshes are one contact component (welded); use \"self_contact\"");
      o.filter.non_colliding.emplace_back(a, b);
    }
  }
  c->finish();
  if (enabled) s.contact = o;
}

inline SceneCheck read_check(const JsonNode& n, const SceneMeshes& m) {
  SceneCheck c;
  c.name = n["name"].string();
  c.reason = n["reason"].string();
  const std::string q = n["quantity"].choice(
      {"centroid", "displacement", "extent", "minimum", "maximum", "max_speed", "turn", "result"});
  c.quantity = q == "centroid"       ? SceneCheck::Quantity::centroid
               : q == "displacement" ? SceneCheck::Quantity::displacement
               : q == "extent"       ? SceneCheck::Quantity::extent
               : q == "minimum"      ? SceneCheck::Quantity::minimum
               : q == "maximum"      ? SceneCheck::Quantity::maximum
               : q == "max_speed"    ? SceneCheck::Quantity::max_speed
               : q == "turn"         ? SceneCheck::Quantity::turn
                                     : SceneCheck::Quantity::result;
  if ((c.quantity == SceneCheck::Quantity::minimum || c.quantity == SceneCheck::Quantity::maximum) &&
      n.has("component") && n["component"].json() == "norm")
    n["component"].fail("minimum / maximum take a coordinate (x, y or z)");
  const auto one = [&](const JsonNode& sel) {
    const auto v = read_selections(sel, m);
    if (v.size() != 1) sel.fail("must select exactly one vertex (selects " + std::to_string(v.size()) + ")");
    return v.front();
  };
  if (c.quantity == SceneCheck::Quantity::result) {
    c.result = n["result"].string();
  } else if (c.quantity == SceneCheck::Quantity::turn) {
    c.from = one(n["from"]);
    c.to = one(n["to"]);
    c.axis = n["axis"].vec3();
    if (!(c.axis.norm() > 0)) n["axis"].fail("must be a non-zero vector");
    c.axis.normalize();
    if (c.from == c.to) n["to"].fail("must differ from \"from\"");
    if (auto r = n.optional("relative_to")) {
      c.ref_from = one((*r)["from"]);
      c.ref_to = one((*r)["to"]);
      if (c.ref_from == c.ref_to) (*r)["to"].fail("must differ from \"from\"");
      r->finish();
    }
  } else {
    c.vertices = read_selections(n["select"], m);
    if (c.quantity != SceneCheck::Quantity::max_speed) {
      const std::string k = n["component"].choice({"x", "y", "z", "norm"});
      c.component = k == "x" ? 0 : k == "y" ? 1 : k == "z" ? 2 : 3;
    }
  }
  if (auto o = n.optional("over")) {
    const std::string w = o->choice({"end", "all_frames", "maximum", "minimum"});
    c.over = w == "end"          ? SceneCheck::Over::end
             : w == "all_frames" ? SceneCheck::Over::all_frames
             : w == "maximum"    ? SceneCheck::Over::maximum
                                 : SceneCheck::Over::minimum;
  }
  if (auto v = n.optional("relative")) c.relative = v->boolean();
  if (auto v = n.optional("at_frame")) {
    c.at_frame = v->integer(0, 1 << 24);
    if (n.has("over")) v->fail("a check has \"at_frame\" or \"over\", not both");
  }
  if (auto v = n.optional("min")) c.min = v->number();
  if (auto v = n.optional("max")) c.max = v->number();
  if (!c.min && !c.max) n.fail("a check needs \"min\" or \"max\"");
  if (c.min && c.max && !(*c.min <= *c.max)) n["max"].fail("must be >= min");
  n.finish();
  return c;
}
} // namespace detail

/// Applies the file's variant `name` ("variants": {name: {"description": .., "set": {pointer: value}}})
/// and removes "variants"; an unknown name is a scene_error listing the variants.
inline void apply_variant(nlohmann::json& j, const std::string& name) {
  if (!j.is_object()) throw scene_error("", "a scene file must be a JSON object");
  if (name.empty()) {
    j.erase("variants");
    return;
  }
  const JsonNode root(j);
  const auto vs = root.optional("variants");
  if (!vs || !vs->json().is_object() || !vs->json().contains(name)) {
    std::string list;
    if (vs && vs->json().is_object())
      for (const auto& it : vs->json().items())
        list += (list.empty() ? "" : ", ") + it.key();
    throw scene_error("/variants",
                      "no variant \"" + name + "\" (variants: " + (list.empty() ? "none" : list) + ")");
  }
  const JsonNode v = (*vs)[name];
  std::vector<std::pair<std::string, nlohmann::json>> sets;
  if (auto d = v.optional("description")) (void)d->string();
  if (auto s = v.optional("set")) {
    s->require_object();
    for (const auto& it : s->json().items())
      sets.emplace_back(it.key(), it.value());
  }
  v.finish();
  nlohmann::json patched = j;
  patched.erase("variants");
  for (const auto& [p, val] : sets)
    detail::set_pointer(patched, p, val, "/variants/" + detail::json_pointer_token(name) + "/set");
  patched["name"] =
      (j.contains("name") && j["name"].is_string() ? j["name"].get<std::string>() : "scene") + "_" + name;
  j = std::move(patched);
}

/// Applies one "POINTER=VALUE" override (VALUE parsed as JSON, else taken as a string).
inline void apply_set(nlohmann::json& j, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0 || assignment[0] != '/')
    throw scene_error("", "--set wants /json/pointer=value (got \"" + assignment + "\")");
  const std::string pointer = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  nlohmann::json value = nlohmann::json::parse(text, nullptr, false);
  if (value.is_discarded()) value = text;
  detail::set_pointer(j, pointer, value, "--set");
}

/// The names of a file's variants (empty when it has none).
inline std::vector<std::string> scene_variants(const nlohmann::json& j) {
  std::vector<std::string> out;
  if (j.is_object() && j.contains("variants") && j["variants"].is_object())
    for (const auto& it : j["variants"].items())
      out.push_back(it.key());
  return out;
}

/// Reads a scene (after apply_variant / apply_set) into a SceneSpec; base_dir is where relative mesh
/// file paths start. Every value is checked (scene_error with the JSON pointer of the bad value).
inline SceneSpec read_scene(const nlohmann::json& j, const std::filesystem::path& base_dir = {}) {
  const JsonNode root(j);
  root.require_object();
  SceneSpec s;
  s.name = root.optional("name") ? root["name"].string() : "scene";
  if (s.name.empty() || s.name.find_first_of("/\\ ") != std::string::npos)
    root["name"].fail("must be a non-empty file name without '/', '\\' or spaces");
  if (auto d = root.optional("description")) s.description = d->string();
  (void)root.has("variants"); // apply_variant's; allowed here so that `validate` reads the base scene
  const auto materials = read_materials(root);
  for (const auto& [name, m] : materials) {
    const JsonNode mat = root["materials"][name];
    if (auto c = mat.optional("bending_scale")) s.shell_settings[name].bending_scale = c->positive();
    if (auto c = mat.optional("tension_field")) s.shell_settings[name].tension_field = c->boolean();
  }
  s.meshes = read_meshes(root, base_dir);
  detail::read_tags(root, s.meshes, materials);
  try {
    validate_mesh(s.meshes.mesh);
  } catch (const std::exception& e) {
    root["tags"].fail(std::string("the tagged mesh is not valid: ") + e.what());
  }
  if (s.meshes.mesh.tagged<1>().empty() && s.meshes.mesh.tagged<2>().empty() &&
      s.meshes.mesh.tagged<3>().empty())
    root["meshes"].fail("no simplex is tagged with a material: nothing to simulate");
  detail::read_connections(root, s);
  detail::read_simulation(root, s);
  if (auto f = root.optional("fixed")) s.fixed = read_selections(*f, s.meshes);
  if (auto sc = root.optional("scripts")) {
    for (const JsonNode& e : sc->elements()) {
      RigidScript r;
      r.vertices = read_selections(e["select"], s.meshes);
      if (auto p = e.optional("pivot")) r.pivot = p->vec3();
      if (auto i = e.optional("interpolation")) r.smooth = i->choice({"linear", "smooth"}) == "smooth";
      const JsonNode keys = e["keyframes"];
      if (keys.size() == 0) keys.fail("needs at least one keyframe");
      for (const JsonNode& k : keys.elements()) {
        RigidKeyframe f;
        f.time = detail::seconds_key(k["time"]);
        if (!r.keys.empty() && !(f.time > r.keys.back().time))
          k["time"].fail("keyframe times must increase (previous " + detail::shortest(r.keys.back().time) +
                         ")");
        if (auto t = k.optional("translate")) f.translate = t->vec3();
        if (auto t = k.optional("rotate")) f.rotation = detail::read_rotation(*t);
        k.finish();
        if (r.keys.empty() && f.time > 0) r.keys.push_back(RigidKeyframe{});
        r.keys.push_back(f);
      }
      e.finish();
      s.scripts.push_back(std::move(r));
    }
  }
  if (auto sc = root.optional("twist_scripts")) {
    for (const JsonNode& e : sc->elements()) {
      TwistScript r;
      r.vertices = read_selections(e["select"], s.meshes);
      {
        std::vector<char> in(static_cast<std::size_t>(s.mesh().vertex_count()), 0);
        for (int v : r.vertices)
          in[static_cast<std::size_t>(v)] = 1;
        const auto rods = s.mesh().tagged<1>();
        if (std::none_of(rods.begin(), rods.end(), [&](int id) {
              const auto ab = s.mesh().simplex<1>(id);
              return in[static_cast<std::size_t>(ab[0])] && in[static_cast<std::size_t>(ab[1])];
            }))
          e["select"].fail("contains no rod edge (both vertices of a rod edge must be selected)");
      }
      if (auto i = e.optional("interpolation")) r.smooth = i->choice({"linear", "smooth"}) == "smooth";
      const JsonNode keys = e["keyframes"];
      if (keys.size() == 0) keys.fail("needs at least one keyframe");
      for (const JsonNode& k : keys.elements()) {
        const double t = detail::seconds_key(k["time"]);
        if (!r.keys.empty() && !(t > r.keys.back().first))
          k["time"].fail("keyframe times must increase (previous " + detail::shortest(r.keys.back().first) +
                         ")");
        const double a = k["degrees"].number() * std::numbers::pi / 180.0;
        k.finish();
        if (r.keys.empty() && t > 0) r.keys.emplace_back(0.0, 0.0);
        r.keys.emplace_back(t, a);
      }
      e.finish();
      s.twist_scripts.push_back(std::move(r));
    }
  }
  detail::read_contact(root, s);
  if (auto o = root.optional("output")) {
    if (auto v = o->optional("every")) s.output.every = v->integer(0, 1 << 24);
    if (auto v = o->optional("velocity")) s.output.velocity = v->boolean();
    if (auto v = o->optional("rod_frames")) s.output.rod_frames = v->boolean();
    o->finish();
  }
  if (auto c = root.optional("checks"))
    for (const JsonNode& e : c->elements())
      s.checks.push_back(detail::read_check(e, s.meshes));
  root.finish();
  return s;
}

} // namespace anydim
#endif // ANYDIM_HAS_JSON
