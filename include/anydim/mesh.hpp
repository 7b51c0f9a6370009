#pragma once
// Umbrella header of the mesh module: the mixed-dimensional simplicial complex, its topology queries,
// validation, readers/writers and generators. (CGAL Mesh_3 tet meshing is in
// <anydim/mesh/cgal_mesh3.hpp>, kept out of this umbrella for its compile cost.)
#include <anydim/mesh/simplicial_complex.hpp>
#include <anydim/mesh/topology.hpp>
