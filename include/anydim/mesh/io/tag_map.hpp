#pragma once
// How the tags of a mesh file (gmsh physical groups, TetGen region attributes and face markers, OBJ
// usemtl / group names) become models and materials of a SimplicialComplex.
//
// A rule gives the material id (an index into TagMap::materials, which the reader copies into the
// complex's table) and optionally the model it expects: an element is tagged as model_of<K> for its
// dimension K, and a rule whose model disagrees (a physical volume mapped to Model::Shell) is an
// io_error naming the file and line. Lookup order: by (dimension, id), by id, by name, then
// default_material; an element with no rule stays untagged (or is an error with require_rule).
#include <anydim/core/errors.hpp>
#include <anydim/mesh/simplicial_complex.hpp>

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace anydim {

struct TagRule {
  int material = 0;
  std::optional<Model> model{}; // if set, must match the element's dimension
};

struct TagMap {
  std::map<std::pair<int, int>, TagRule> by_dim_id; // (element dimension, file tag)
  std::map<int, TagRule> by_id;                     // file tag (gmsh physical, TetGen attribute/marker)
  std::map<std::string, TagRule> by_name;           // gmsh physical name, OBJ usemtl / g / o name
  std::optional<int> default_material{};            // for elements without a rule
  bool require_rule = false;                        // an element without a rule is an io_error
  std::vector<Material> materials;                  // copied into the complex; rules index it

  /// The rule for an element of dimension K with file tag `id` (or none: pass nullopt) and `name`.
  [[nodiscard]] std::optional<TagRule> find(int K, std::optional<int> id, const std::string& name) const {
    if (id) {
      if (auto it = by_dim_id.find({K, *id}); it != by_dim_id.end()) return it->second;
      if (auto it = by_id.find(*id); it != by_id.end()) return it->second;
    }
    if (!name.empty())
      if (auto it = by_name.find(name); it != by_name.end()) return it->second;
    if (default_material) return TagRule{*default_material, std::nullopt};
    return std::nullopt;
  }
};

/// Label the writers use for material m in OBJ usemtl lines.
inline std::string material_label(int m) {
  return m < 0 ? "anydim_untagged" : "anydim_material_" + std::to_string(m);
}

/// The tag map that reads back what the writers of this module wrote for c: OBJ/PLY labels,
/// msh physical tags and TetGen attributes/markers (material m <-> file tag m + 1), and c's materials.
inline TagMap tag_map_for(const SimplicialComplex& c) {
  TagMap t;
  t.materials = c.material_table();
  for (int m = 0; m < c.material_count(); ++m) {
    t.by_id[m + 1] = TagRule{m, std::nullopt};
    t.by_name[material_label(m)] = TagRule{m, std::nullopt};
  }
  return t;
}

namespace detail {
/// Copies the tag map's materials into c (call once, before applying rules).
inline void install_materials(SimplicialComplex& c, const TagMap& t) {
  for (const auto& m : t.materials)
    c.add_material(m);
}
/// Tags K-simplex id by the rule for (id, name); `fail` raises an io_error with file:line.
template <int K, class Fail>
void apply_tag(SimplicialComplex& c, int simplex, const TagMap& t, std::optional<int> file_tag,
               const std::string& name, Fail&& fail) {
  const auto rule = t.find(K, file_tag, name);
  if (!rule) {
    if (t.require_rule)
      fail("no tag rule for ", simplex_name(K), " with tag ", file_tag ? std::to_string(*file_tag) : "(none)",
           name.empty() ? "" : " / name '" + name + "'");
    return;
  }
  if (rule->model && model_dimension(*rule->model) != K)
    fail("tag ", file_tag ? std::to_string(*file_tag) : name, " maps to model ", model_name(*rule->model),
         " but the element is a ", K, "-simplex (", simplex_name(K), ", model ", model_name(model_of<K>),
         ")");
  if (rule->material < 0 || rule->material >= static_cast<int>(t.materials.size()))
    fail("tag ", file_tag ? std::to_string(*file_tag) : name, " maps to material ", rule->material,
         " but the tag map lists ", t.materials.size(), " materials");
  const int old = c.material<K>(simplex);
  if (old >= 0 && old != rule->material)
    fail(c.describe<K>(simplex), " is tagged twice, with materials ", old, " and ", rule->material);
  c.tag<K>(simplex, rule->material);
}
} // namespace detail

} // namespace anydim
