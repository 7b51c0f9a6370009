// Table 6.1 of the thesis reproduced: every shipped scene file (scenes/*.json) run from its file,
// single thread, with the thesis's frame counts (--quick: the file's quick_frames), beside the
// thesis's columns (#vertices, #rod edges, #shell faces, #tetrahedra, #frames, total time on a
// 2.8 GHz Core i7). Printed per scene and variant: our counts, total time, ms/frame, the thesis's
// ms/frame and the ratio, Newton iterations per frame, contact pairs and the contact stage's share of
// the step time, and whether the scene's own checks passed. Each Table 6.1 row runs twice, as shipped
// and with contact forced on (thickness 1 mm, self contact, friction 0.1, initial intersections and
// proximity ignored) where the file has none, so that the contact cost is in the same run.
//
//   ./bench/bench_scenes [--quick] [--out DIR] [--only NAME]
// results/bench_scenes.json: <scene>[_<variant>]_{ms_per_frame, newton_per_frame, ratio, ...}.
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked
#include <anydim/scene.hpp>

#include "harness.hpp"

#if defined(ANYDIM_HAS_TBB)
#include <tbb/global_control.h>
#endif

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#ifndef ANYDIM_SCENES_DIR
#define ANYDIM_SCENES_DIR "scenes"
#endif

using namespace anydim;

namespace {

/// One row of Table 6.1 (thesis ch. 6): counts, frames and total seconds.
struct ThesisRow {
  const char* label;
  const char* scene;
  const char* variant;
  int vertices, rod_edges, shell_faces, tets, frames;
  double seconds;
};
// "-" in the table is 0 here.
constexpr ThesisRow table61[] = {
    {"Toy ball", "toy_ball", "", 229, 203, 96, 226, 1300, 218.301},
    {"Sticky hands (purple)", "sticky_hands", "", 200, 19, 292, 0, 1000, 115.605},
    {"Sticky hands (red)", "sticky_hands", "red", 200, 19, 292, 0, 1000, 200.095},
    {"Sticky hands (green)", "sticky_hands", "green", 200, 19, 292, 0, 1000, 212.095},
    {"Sticky hands (blue)", "sticky_hands", "blue", 200, 19, 292, 0, 2000, 221.073},
    {"Jellyfish (single)", "jellyfish", "", 1465, 1273, 0, 454, 200, 528.271},
    {"Nylon frisbee", "frisbee", "coupled_rim", 289, 64, 512, 0, 700, 24.8301},
    {"Umbrella", "umbrella", "", 3168, 198, 6144, 0, 600, 4364.83},
    {"Sandwich composite", "sandwich", "", 395, 0, 1510, 600, 5000, 1311.2},
};

struct Run {
  std::map<std::string, double> res;
  int checks = 0, failed = 0;
  bool ran = false;
  std::string error;
};

Run run_scene(const std::filesystem::path& file, const std::string& variant, bool quick, bool force_contact) {
  Run r;
  try {
    nlohmann::json j = parse_json_file(file.string());
    apply_variant(j, variant);
    if (force_contact && !j.contains("contact"))
      j["contact"] = {{"thickness", 1e-3},
                      {"friction", 0.1},
                      {"self_contact", true},
                      {"ignore_initial_intersections", true},
                      {"ignore_initial_proximity", true}};
    const SceneSpec s = read_scene(j, file.parent_path());
    SceneSimulation sim(s);
    const int n = quick ? s.quick_frames : s.frames;
    for (int f = 0; f < n; ++f)
      (void)sim.step_frame();
    r.res = sim.results();
    if (!force_contact)
      for (const auto& c : sim.check_outcomes()) {
        ++r.checks;
        r.failed += c.passed ? 0 : 1;
      }
    r.ran = true;
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

std::string count(double ours, int thesis) {
  return std::to_string(static_cast<long>(ours)) + " / " +
         (thesis > 0 ? std::to_string(thesis) : std::string("-"));
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_scenes");
#if defined(ANYDIM_HAS_TBB)
  // single thread, as Table 6.1 (the assembly's parallel_for would otherwise use every core)
  const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
#endif
  bench::Results out(args);
  std::string only;
  for (std::size_t i = 0; i + 1 < args.rest.size(); ++i)
    if (args.rest[i] == "--only") only = args.rest[i + 1];
  const std::filesystem::path dir = ANYDIM_SCENES_DIR;

  std::printf("Table 6.1 (thesis: 2.8 GHz Core i7, single thread) beside this machine (single thread)%s\n",
              args.quick ? ", --quick: the files' quick_frames" : "");
  bench::Table t({"scene", "#vertices", "#rod edges", "#shell faces", "#tets", "#frames", "total [s]",
                  "ms/frame", "thesis ms/frame", "ratio", "Newton/frame", "contact on: ms/frame", "ratio",
                  "contact share", "checks"});
  for (const ThesisRow& row : table61) {
    if (!only.empty() && only != row.scene) continue;
    const std::filesystem::path file = dir / (std::string(row.scene) + ".json");
    const std::string key = std::string(row.scene) + (row.variant[0] ? std::string("_") + row.variant : "");
    if (!std::filesystem::exists(file)) {
      t.row({row.label, "-", "-", "-", "-", std::to_string(row.frames), "no scene file", "", "", "", "", "",
             "", "", ""});
      continue;
    }
    const Run a = run_scene(file, row.variant, args.quick, false);
    const Run b = run_scene(file, row.variant, args.quick, true);
    if (!a.ran || !b.ran) {
      t.row({row.label, "-", "-", "-", "-", "-", "failed: " + (a.ran ? b.error : a.error), "", "", "", "", "",
             "", "", ""});
      out.set(key + "_failed", 1);
      continue;
    }
    const double thesis_ms = 1e3 * row.seconds / row.frames;
    const double ms = a.res.at("ms_per_frame"), ms_c = b.res.at("ms_per_frame");
    t.row({row.label, count(a.res.at("vertices"), row.vertices), count(a.res.at("rod_edges"), row.rod_edges),
           count(a.res.at("shell_faces"), row.shell_faces), count(a.res.at("tets"), row.tets),
           count(a.res.at("frames"), row.frames),
           bench::fmt(a.res.at("seconds"), "%.2f") + " / " + bench::fmt(row.seconds, "%.1f"),
           bench::fmt(ms, "%.2f"), bench::fmt(thesis_ms, "%.1f"), bench::fmt(thesis_ms / ms, "%.0fx"),
           bench::fmt(a.res.at("newton_per_frame"), "%.2f"), bench::fmt(ms_c, "%.2f"),
           bench::fmt(thesis_ms / ms_c, "%.0fx"), bench::fmt(100 * b.res.at("contact_share"), "%.0f%%"),
           std::to_string(a.checks - a.failed) + "/" + std::to_string(a.checks)});
    for (const auto& [k, v] : a.res)
      out.set(key + "_" + k, v);
    out.set(key + "_thesis_ms_per_frame", thesis_ms);
    out.set(key + "_ratio", thesis_ms / ms);
    out.set(key + "_contact_ms_per_frame", ms_c);
    out.set(key + "_contact_ratio", thesis_ms / ms_c);
    out.set(key + "_contact_share", b.res.at("contact_share"));
    out.set(key + "_contact_pairs_per_frame", b.res.at("contact_pairs_per_frame"));
    out.set(key + "_checks_failed", a.failed);
  }
  t.print();

  // the other shipped scenes and variants (not in Table 6.1): as shipped
  std::printf("\nThe other scenes and variants (not in Table 6.1), as shipped\n");
  bench::Table o({"scene", "#vertices", "#rod edges", "#shell faces", "#tets", "#frames", "ms/frame",
                  "Newton/frame", "contact share", "checks"});
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const std::string name = f.stem().string();
    if (!only.empty() && only != name) continue;
    const nlohmann::json j = parse_json_file(f.string());
    std::vector<std::string> variants{""};
    for (const auto& v : scene_variants(j))
      variants.push_back(v);
    for (const auto& v : variants) {
      bool in_table = false;
      for (const ThesisRow& row : table61)
        in_table = in_table || (name == row.scene && v == row.variant);
      if (in_table) continue;
      const Run a = run_scene(f, v, args.quick, false);
      const std::string key = name + (v.empty() ? "" : "_" + v);
      if (!a.ran) {
        o.row({key, "failed: " + a.error, "", "", "", "", "", "", "", ""});
        out.set(key + "_failed", 1);
        continue;
      }
      o.row({key, bench::fmt(a.res.at("vertices"), "%.0f"), bench::fmt(a.res.at("rod_edges"), "%.0f"),
             bench::fmt(a.res.at("shell_faces"), "%.0f"), bench::fmt(a.res.at("tets"), "%.0f"),
             bench::fmt(a.res.at("frames"), "%.0f"), bench::fmt(a.res.at("ms_per_frame"), "%.2f"),
             bench::fmt(a.res.at("newton_per_frame"), "%.2f"),
             bench::fmt(100 * a.res.at("contact_share"), "%.0f%%"),
             std::to_string(a.checks - a.failed) + "/" + std::to_string(a.checks)});
      for (const auto& [k, x] : a.res)
        out.set(key + "_" + k, x);
      out.set(key + "_checks_failed", a.failed);
    }
  }
  o.print();
  out.write();
  return 0;
}
