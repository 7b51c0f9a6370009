#pragma once
// Materials of the connect_* scenes (also used by tests through connect_toy_scene.hpp).
#include <anydim/mesh.hpp>

namespace anydim::scenes {

inline Material material(const char* name, double young, double density, double thickness = 1e-2,
                         double radius = 5e-3, double poisson = 0.3) {
  Material m;
  m.name = name;
  m.young = young;
  m.density = density;
  m.thickness = thickness;
  m.rod_radii = {radius, radius};
  m.poisson = poisson;
  return m;
}
inline GenerateOptions gen(const Material& m) {
  return {m, true};
}

} // namespace anydim::scenes
