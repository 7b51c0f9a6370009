// anydim: the scene runner (docs/scene_format.md). One command runs a scene file of rods, shells and
// solids on one mesh, writes ParaView frames and a results file, and checks what the scene must show.
//
//   anydim run SCENE [--variant V] [--frames N] [--quick] [--out DIR] [--every K] [--set /ptr=value ...]
//                    [--check] [--no-frames] [--threads N] [--checkpoint-every K] [--resume FILE]
//   anydim validate SCENE [--variant V] [--connections]  (every variant when none is named)
//   anydim list                             the shipped scenes with their variants
//   anydim inspect DIR/<scene>.pvd          read back every frame of a run's output and summarise it
//
// SCENE is a path, or the name of a shipped scene (scenes/<name>.json). Output of `run`:
//   DIR/<scene>.pvd                 ParaView collection, rewritten after every frame (always complete)
//   DIR/<scene>/frame_NNNNN.vtu     binary appended VTU frames (zlib when available): point data
//                                   velocity, model, rod_radius; cell data dimension, model,
//                                   material, component, m1 (rod edges' material director)
//   DIR/results/<scene>.json        flat name -> number (frames, ms_per_frame, newton_per_frame, ...,
//                                   state_hash: 48 bits of a hash of the final DOFs' and velocities'
//                                   bits, equal for two runs only when their final states are)
//   DIR/checkpoints/<scene>_NNNNN.ckpt   with --checkpoint-every K: the whole state after every K-th
//                                   frame NNNNN (integrate/checkpoint.hpp; written to .tmp, renamed)
// --resume FILE continues a run from such a checkpoint (of the same scene, variant and --set values:
// anything else that changes the model is a bad input, exit 2) to the scene's frame count (or
// --frames / --quick, counted from frame 0): the frames after it are bit for bit those of the run
// that wrote it, DIR/<scene>.pvd keeps its entries before the checkpoint's time and lists the
// resumed frames after them, and results count the frames of both runs.
// Exit status: 0 success, 1 a failed check (with --check) or a failed step, 2 bad command line or
// scene (the message names the JSON pointer), 130 interrupted by SIGINT after a complete frame.
#include <anydim/mesh/io/pvd.hpp>
#include <anydim/mesh/io/vtu_appended.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked
#include <anydim/scene.hpp>

#include <CLI/CLI.hpp>
#if defined(ANYDIM_HAS_TBB)
#include <tbb/global_control.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#ifndef ANYDIM_SCENES_DIR
#define ANYDIM_SCENES_DIR "scenes"
#endif

namespace fs = std::filesystem;
using namespace anydim;

namespace {

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_sigint(int) {
  g_interrupted = 1;
}

/// The scenes directory: $ANYDIM_SCENES, else share/anydim/scenes beside an installed binary, else the
/// source tree's scenes/ this program was built from.
fs::path scenes_dir() {
  if (const char* e = std::getenv("ANYDIM_SCENES")) return e;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "anydim" / "scenes";
    if (fs::is_directory(installed, ec)) return installed;
  }
  return ANYDIM_SCENES_DIR;
}

/// A scene argument: an existing path, or the name of a shipped scene.
fs::path resolve_scene(const std::string& arg) {
  if (fs::exists(arg)) return arg;
  const fs::path shipped = scenes_dir() / (arg + ".json");
  if (fs::exists(shipped)) return shipped;
  raise<io_error>("no scene file \"", arg, "\" (nor ", shipped.string(),
                  "; `anydim list` shows the shipped scenes)");
}

struct Loaded {
  nlohmann::json json;
  SceneSpec spec;
};

Loaded load(const fs::path& file, const std::string& variant, const std::vector<std::string>& sets) {
  Loaded l;
  l.json = parse_json_file(file.string());
  apply_variant(l.json, variant);
  for (const auto& s : sets)
    apply_set(l.json, s);
  l.spec = read_scene(l.json, file.parent_path());
  return l;
}

/// Per-vertex model (largest tagged simplex dimension through it, 0 none) and rod radius.
void vertex_tags(const SimplicialComplex& c, std::vector<double>& model, std::vector<double>& radius) {
  model.assign(static_cast<std::size_t>(c.vertex_count()), 0.0);
  radius.assign(model.size(), 0.0);
  auto mark = [&]<int K>(std::integral_constant<int, K>) {
    for (int id : c.tagged<K>())
      for (int v : c.simplex<K>(id)) {
        auto& m = model[static_cast<std::size_t>(v)];
        m = std::max(m, double(K));
        if constexpr (K == 1)
          radius[static_cast<std::size_t>(v)] = std::max(
              radius[static_cast<std::size_t>(v)], c.material_at(c.material<1>(id)).rod_radii.maxCoeff());
      }
  };
  mark(std::integral_constant<int, 1>{});
  mark(std::integral_constant<int, 2>{});
  mark(std::integral_constant<int, 3>{});
}

class FrameOutput {
public:
  /// resumed: continue DIR/<scene>.pvd, keeping its frames before the simulation's time.
  FrameOutput(const fs::path& out, const SceneSimulation& sim, int every, bool resumed)
      : dir_(out), every_(every),
        pvd_(resumed ? PvdWriter(out, sim.spec().name, PvdWriter::Resume{sim.integrator().time()})
                     : PvdWriter(out, sim.spec().name)) {
    fs::create_directories(out / sim.spec().name);
    const SimplicialComplex& c = sim.spec().mesh();
    vertex_tags(c, model_, radius_);
    cells_ = vtu_cells(c);
    const auto& comps = sim.connected().connections.components;
    component_.resize(cells_.size(), -1.0);
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      const auto [K, id] = std::pair{cells_[i].dimension, cells_[i].id};
      const bool tagged = K == 1 ? c.is_tagged<1>(id) : K == 2 ? c.is_tagged<2>(id) : c.is_tagged<3>(id);
      if (tagged) component_[i] = comps.of(static_cast<Model>(K), id);
    }
  }
  void write(const SceneSimulation& sim, bool force = false) {
    const int f = sim.frame();
    if (every_ <= 0 || (!force && f % every_ != 0) || f == last_) return;
    last_ = f;
    const SimplicialComplex& c = sim.spec().mesh();
    const auto& q = sim.dofs();
    const auto& v = sim.integrator().velocity();
    std::vector<Vec3> x(static_cast<std::size_t>(c.vertex_count())), vel(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      x[i] = q.segment<3>(3 * static_cast<Eigen::Index>(i));
      vel[i] = v.segment<3>(3 * static_cast<Eigen::Index>(i));
    }
    std::vector<VertexField> pf{VertexField::scalar("model", model_),
                                VertexField::scalar("rod_radius", radius_)};
    if (sim.spec().output.velocity) pf.push_back(VertexField::vector("velocity", vel));
    std::vector<VtuCellField> cf{VtuCellField::scalar("component", component_)};
    if (sim.spec().output.rod_frames) {
      std::vector<Vec3> m1(cells_.size(), Vec3::Zero());
      const auto& model = sim.connected().model;
      const auto& rod_edge = sim.connected().scene.rod_edge_of;
      for (std::size_t i = 0; i < cells_.size(); ++i) {
        if (cells_[i].dimension != 1) continue;
        const int e = rod_edge[static_cast<std::size_t>(cells_[i].id)];
        if (e < 0) continue;
        const auto& ab = model.frames().edge(e);
        const double theta = q[model.layout().angle(e)];
        m1[i] = model.frames().material_frame<double>(e, x[static_cast<std::size_t>(ab[0])],
                                                      x[static_cast<std::size_t>(ab[1])], theta)[0];
      }
      cf.push_back(VtuCellField::vector("m1", m1));
    }
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.vtu", f);
    const std::string rel = sim.spec().name + "/" + name;
    write_vtu_appended((dir_ / rel).string(), c, pf, cf, x);
    pvd_.add(sim.integrator().time(), rel);
  }

private:
  fs::path dir_;
  int every_;
  PvdWriter pvd_;
  std::vector<double> model_, radius_, component_;
  std::vector<VtuCell> cells_;
  int last_ = -1;
};

void write_results(const fs::path& out, const SceneSimulation& sim, const std::vector<CheckOutcome>& checks,
                   bool interrupted, bool step_failed = false) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : sim.results())
    j[k] = v;
  j["interrupted"] = interrupted ? 1 : 0;
  j["failed"] = step_failed ? 1 : 0; // a step failed: the run stopped early
  int failed = 0;
  for (const auto& c : checks)
    failed += c.passed ? 0 : 1;
  j["checks"] = static_cast<double>(checks.size());
  j["checks_failed"] = failed;
  fs::create_directories(out / "results");
  std::ofstream f(out / "results" / (sim.spec().name + ".json"));
  f << j.dump(2) << "\n";
  if (!f) raise<io_error>("cannot write ", (out / "results" / (sim.spec().name + ".json")).string());
}

std::string clock(double s) {
  char b[32];
  if (s < 60)
    std::snprintf(b, sizeof b, "%.1f s", s);
  else
    std::snprintf(b, sizeof b, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return b;
}

/// Writes DIR/checkpoints/<scene>_NNNNN.ckpt; returns its path, size and the seconds it took.
struct CheckpointWritten {
  fs::path path;
  std::uint64_t bytes = 0;
  double seconds = 0;
};
CheckpointWritten write_checkpoint(const fs::path& out, SceneSimulation& sim) {
  const fs::path dir = out / "checkpoints";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) raise<io_error>(dir.string(), ": cannot create the checkpoint directory (", ec.message(), ")");
  char name[32];
  std::snprintf(name, sizeof name, "_%05d.ckpt", sim.frame());
  CheckpointWritten w{dir / (sim.spec().name + name)};
  const auto t0 = std::chrono::steady_clock::now();
  w.bytes = sim.save_checkpoint(w.path);
  w.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return w;
}

int run(const fs::path& file, const std::string& variant, const std::vector<std::string>& sets, int frames,
        bool quick, const fs::path& out, int every, bool no_frames, bool check, int checkpoint_every,
        const std::string& resume) {
  Loaded l = load(file, variant, sets);
  SceneSpec& s = l.spec;
  const int n = frames > 0 ? frames : quick ? s.quick_frames : s.frames;
  std::printf("%s: %d vertices, %zu rod edges, %zu shell faces, %zu tets; %d frames of %g s\n",
              s.name.c_str(), s.mesh().vertex_count(), s.mesh().tagged<1>().size(),
              s.mesh().tagged<2>().size(), s.mesh().tagged<3>().size(), n,
              s.integrator.dt * s.steps_per_frame);
  if (!out.empty()) {
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec || !fs::is_directory(out))
      raise<io_error>("--out: cannot create directory \"", out.string(), "\"");
  }
  if (checkpoint_every > 0 && out.empty())
    raise<input_error>("--checkpoint-every: checkpoints go to --out DIR/checkpoints, and --out is empty");
  SceneSimulation sim(s);
  if (!resume.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    sim.load_checkpoint(resume);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (sim.frame() > n)
      raise<input_error>("--resume: the checkpoint is at frame ", sim.frame(), ", past the run's ", n,
                         " frames");
    std::printf("resumed from %s at frame %d (t = %g s; %llu bytes read in %.3f ms)\n", resume.c_str(),
                sim.frame(), sim.integrator().time(), static_cast<unsigned long long>(fs::file_size(resume)),
                1e3 * sec);
  }
  std::printf("%zu connections (%d point, %d curve, %d surface), %lld DOFs%s\n",
              sim.connected().connections.connections.size(),
              sim.connected().connections.count(ConnectionType::point),
              sim.connected().connections.count(ConnectionType::curve),
              sim.connected().connections.count(ConnectionType::surface),
              static_cast<long long>(sim.dofs().size()), s.contact ? ", contact on" : "");
  std::optional<FrameOutput> output;
  if (!no_frames && !out.empty())
    output.emplace(out, sim, every >= 0 ? every : s.output.every, !resume.empty());
  // the first frame: always written on a fresh run; on a resumed one as any other frame (the
  // collection already lists the earlier ones)
  if (output) output->write(sim, resume.empty());
  std::signal(SIGINT, on_sigint);
  const bool tty = isatty(fileno(stderr)) != 0;
  const auto t0 = std::chrono::steady_clock::now();
  bool interrupted = false;
  const int first = sim.frame();
  int checkpoints = 0;
  CheckpointWritten last_checkpoint;
  double checkpoint_seconds = 0;
  std::string failure; // a step that failed (step_error): the run stops there with complete output
  for (int f = first; f < n; ++f) {
    FrameReport r;
    try {
      r = sim.step_frame();
    } catch (const step_error& e) {
      failure = e.what();
      std::fprintf(stderr, "%sanydim: frame %d failed: %s\n", tty ? "\n" : "", f + 1, e.what());
      break;
    }
    if (output) output->write(sim);
    if (checkpoint_every > 0 && sim.frame() % checkpoint_every == 0) {
      last_checkpoint = write_checkpoint(out, sim);
      checkpoint_seconds += last_checkpoint.seconds;
      ++checkpoints;
      if (!tty)
        std::printf("checkpoint %s (%llu bytes, %.3f ms)\n", last_checkpoint.path.string().c_str(),
                    static_cast<unsigned long long>(last_checkpoint.bytes), 1e3 * last_checkpoint.seconds);
    }
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = el / (f + 1 - first) * (n - f - 1);
    if (tty) {
      const int w = 24, done = (f + 1) * w / n;
      std::fprintf(stderr, "\r[%s%s] frame %d/%d  %s  ETA %s  %.1f ms/frame  Newton %d  contact %d   ",
                   std::string(static_cast<std::size_t>(done), '#').c_str(),
                   std::string(static_cast<std::size_t>(w - done), ' ').c_str(), f + 1, n, clock(el).c_str(),
                   clock(eta).c_str(), 1e3 * r.seconds, r.newton_iterations, r.contact_pairs);
    } else {
      std::printf("frame %d/%d  %.2f ms  Newton %d  contact pairs %d%s\n", f + 1, n, 1e3 * r.seconds,
                  r.newton_iterations, r.contact_pairs,
                  r.intersections >= 0 ? (" intersections " + std::to_string(r.intersections)).c_str() : "");
    }
    if (g_interrupted) {
      interrupted = true;
      break;
    }
  }
  if (tty) std::fprintf(stderr, "\n");
  if (output) output->write(sim, true);
  if (checkpoints > 0)
    std::printf("%d checkpoints, %.3f ms each, last %s (%llu bytes)\n", checkpoints,
                1e3 * checkpoint_seconds / checkpoints, last_checkpoint.path.string().c_str(),
                static_cast<unsigned long long>(last_checkpoint.bytes));
  const auto checks = sim.check_outcomes();
  const auto res = sim.results();
  std::printf("%d frames, %.3f ms/frame, %.2f Newton iterations/frame, %.1f contact pairs/frame, final "
              "energy %.6g J\n",
              sim.frame(), res.at("ms_per_frame"), res.at("newton_per_frame"),
              res.at("contact_pairs_per_frame"), res.at("final_energy"));
  std::printf("stages:");
  for (const auto& st : sim.integrator().timer().stages())
    std::printf("  %s %.3f s", st.c_str(), sim.integrator().timer().at(st).seconds);
  std::printf("\n");
  int failed = 0;
  for (const auto& c : checks) {
    std::printf("check: %s\n", c.describe().c_str());
    failed += c.passed ? 0 : 1;
  }
  if (!out.empty()) {
    write_results(out, sim, checks, interrupted, !failure.empty());
    std::printf("wrote %s\n", (out / "results" / (s.name + ".json")).string().c_str());
  }
  for (const auto& [k, x] : res)
    if (!std::isfinite(x)) {
      std::printf("result %s is not finite\n", k.c_str());
      return 1;
    }
  if (!failure.empty()) {
    std::printf("stopped after frame %d: a step failed (output complete up to it)\n", sim.frame());
    return 1;
  }
  if (interrupted) {
    std::printf("interrupted after frame %d (output complete)\n", sim.frame());
    return 130;
  }
  return check && failed > 0 ? 1 : 0;
}

/// One line per connection: what an override's `id` matches (docs/scene_format.md "Connections").
void print_connections(const SceneSpec& s) {
  for (const Connection& c : s.connections.connections) {
    const Vec3 x = s.mesh().position(c.vertices.front());
    std::printf("  %3d %-7s %-12s components %d, %d  %zu vertices, first %d at (%.4g, %.4g, %.4g)\n", c.id,
                connection_type_name(c.type), s.connections.pair_name(c).c_str(), c.components[0],
                c.components[1], c.vertices.size(), c.vertices.front(), x.x(), x.y(), x.z());
  }
}

int validate(const fs::path& file, const std::string& variant, bool connections) {
  const nlohmann::json base = parse_json_file(file.string());
  std::vector<std::string> variants{""};
  if (variant.empty())
    for (const auto& v : scene_variants(base))
      variants.push_back(v);
  else
    variants = {variant};
  for (const auto& v : variants) {
    nlohmann::json j = base;
    apply_variant(j, v);
    const SceneSpec s = read_scene(j, file.parent_path());
    std::printf(
        "%s: valid (%d vertices, %zu rod edges, %zu shell faces, %zu tets, %zu connections, %zu checks)\n",
        s.name.c_str(), s.mesh().vertex_count(), s.mesh().tagged<1>().size(), s.mesh().tagged<2>().size(),
        s.mesh().tagged<3>().size(), s.connections.connections.size(), s.checks.size());
    if (connections) print_connections(s);
  }
  return 0;
}

int list() {
  const fs::path dir = scenes_dir();
  if (!fs::is_directory(dir))
    raise<io_error>("scenes directory \"", dir.string(), "\" does not exist (set ANYDIM_SCENES)");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const nlohmann::json j = parse_json_file(f.string());
    std::string variants;
    for (const auto& v : scene_variants(j))
      variants += " " + v;
    std::string d = j.value("description", std::string());
    if (d.size() > 90) d = d.substr(0, 87) + "...";
    std::printf("%-22s %s%s\n", f.stem().string().c_str(), d.c_str(),
                variants.empty() ? "" : ("\n" + std::string(23, ' ') + "variants:" + variants).c_str());
  }
  return 0;
}

/// Reads every frame a .pvd lists (read_vtu_appended) and prints a summary; io_error on any defect.
int inspect(const fs::path& pvd) {
  std::ifstream in(pvd);
  if (!in) raise<io_error>("cannot open \"", pvd.string(), "\"");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.find("</VTKFile>") == std::string::npos)
    raise<io_error>(pvd.string(), ": not a complete VTK collection");
  int frames = 0;
  double last_time = 0;
  std::size_t at = 0;
  int vertices = 0;
  bool compressed = false;
  while ((at = text.find("<DataSet", at)) != std::string::npos) {
    const auto end = text.find("/>", at);
    const std::string tag = text.substr(at, end - at);
    at = end;
    auto attr = [&](const std::string& name) {
      const auto p = tag.find(name + "=\"");
      if (p == std::string::npos) raise<io_error>(pvd.string(), ": a DataSet without ", name);
      const auto q = tag.find('"', p + name.size() + 2);
      return tag.substr(p + name.size() + 2, q - p - name.size() - 2);
    };
    const VtuFrame f = read_vtu_appended((pvd.parent_path() / attr("file")).string());
    for (int v = 0; v < f.mesh.vertex_count(); ++v)
      if (!f.mesh.position(v).allFinite()) raise<io_error>(attr("file"), ": vertex ", v, " is not finite");
    vertices = f.mesh.vertex_count();
    compressed = f.compressed;
    last_time = std::stod(attr("timestep"));
    ++frames;
  }
  std::printf("%s: %d frames, %d vertices, last time %g s, %s\n", pvd.string().c_str(), frames, vertices,
              last_time, compressed ? "zlib-compressed" : "uncompressed");
  return frames > 0 ? 0 : 1;
}

} // namespace

void anydim_install_tetmesh(); // tetmesh.cpp: the scene reader's "tetmesh" generator (CGAL Mesh_3)

int main(int argc, char** argv) {
  anydim_install_tetmesh();
  CLI::App app{"anydim: rods, shells and solids on one mesh, from a scene file (docs/scene_format.md)"};
  app.require_subcommand(1);
  std::string scene, variant;
  std::vector<std::string> sets;
  int frames = 0, every = -1;
  bool quick = false, no_frames = false, check = false;
  std::string out = "anydim_out";
  auto* r = app.add_subcommand("run", "simulate a scene, write ParaView frames and results");
  r->add_option("scene", scene, "scene file, or the name of a shipped scene")->required();
  r->add_option("--variant", variant, "one of the file's variants");
  r->add_option("--frames", frames, "number of frames (default: the file's)")->check(CLI::PositiveNumber);
  r->add_flag("--quick", quick, "the file's quick_frames");
  r->add_option("--out", out, "output directory")->capture_default_str();
  r->add_option("--every", every, "VTU frame every K frames (default: the file's output.every)")
      ->check(CLI::NonNegativeNumber);
  r->add_flag("--no-frames", no_frames, "write no VTU frames (results only)");
  r->add_option("--set", sets, "/json/pointer=value override (repeatable)");
  r->add_flag("--check", check, "exit 1 when a check of the scene fails");
  int checkpoint_every = 0;
  std::string resume;
  r->add_option("--checkpoint-every", checkpoint_every,
                "write DIR/checkpoints/<scene>_NNNNN.ckpt after every K-th frame (0: none)")
      ->check(CLI::NonNegativeNumber);
  r->add_option("--resume", resume, "continue from a checkpoint of this scene to its frame count")
      ->check(CLI::ExistingFile);
  int threads = 0;
  r->add_option("--threads", threads, "threads of the parallel assembly (default: every core)")
      ->check(CLI::PositiveNumber);
  auto* v = app.add_subcommand("validate", "read and check a scene file (every variant)");
  v->add_option("scene", scene, "scene file or shipped scene name")->required();
  v->add_option("--variant", variant, "only this variant");
  bool connections = false;
  v->add_flag("--connections", connections, "list the classified connections (the ids overrides match)");
  auto* l = app.add_subcommand("list", "the shipped scenes and their variants");
  std::string pvd;
  auto* ins = app.add_subcommand("inspect", "read back every frame of a run's .pvd and summarise it");
  ins->add_option("pvd", pvd, "DIR/<scene>.pvd")->required()->check(CLI::ExistingFile);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    if (l->parsed()) return list();
    if (ins->parsed()) return inspect(pvd);
    const fs::path file = resolve_scene(scene);
    if (v->parsed()) return validate(file, variant, connections);
#if defined(ANYDIM_HAS_TBB)
    std::optional<tbb::global_control> limit;
    if (threads > 0)
      limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
#endif
    return run(file, variant, sets, frames, quick, out, every, no_frames, check, checkpoint_every, resume);
  } catch (const scene_error& e) {
    std::fprintf(stderr, "anydim: scene error: %s\n", e.what());
    return 2;
  } catch (const io_error& e) {
    std::fprintf(stderr, "anydim: %s\n", e.what());
    return 2;
  } catch (const input_error& e) {
    std::fprintf(stderr, "anydim: bad input: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "anydim: %s\n", e.what());
    return 1;
  }
}
