#pragma once
// Mesh readers and writers: OBJ, gmsh .msh (2.2 / 4.1 ASCII), TetGen, VTK .vtu, PLY (+ point clouds).
#include <anydim/mesh/io/gmsh.hpp>
#include <anydim/mesh/io/obj.hpp>
#include <anydim/mesh/io/ply.hpp>
#include <anydim/mesh/io/tag_map.hpp>
#include <anydim/mesh/io/tetgen.hpp>
#include <anydim/mesh/io/vtu.hpp>
