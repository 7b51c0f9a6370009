#pragma once
// Umbrella header of the mesh module: the mixed-dimensional simplicial complex, its topology queries,
// validation, generators, conforming unions, readers and writers. (CGAL Mesh_3 tet meshing is in
// <anydim/mesh/cgal_mesh3.hpp>, kept out of this umbrella for its compile cost.)
#include <anydim/mesh/generate.hpp>
#include <anydim/mesh/implicit_concepts.hpp>
#include <anydim/mesh/io.hpp>
#include <anydim/mesh/merge.hpp>
#include <anydim/mesh/quality.hpp>
#include <anydim/mesh/simplicial_complex.hpp>
#include <anydim/mesh/topology.hpp>
#include <anydim/mesh/validate.hpp>
