#pragma once
// Umbrella header of the contact module (geometric layer of collisions and contact for rods, shells
// and solids on one mixed simplicial mesh): primitives and pair rules, closest-point distances,
// conservative CCD, BVH broad phase, primitives of a SimplicialComplex. (The exact intersection
// checker, <anydim/contact/intersections.hpp>, is kept out of this umbrella for CGAL's compile cost.)
// Derivations and guarantees: docs/contact.md.
#include <anydim/contact/bvh.hpp>
#include <anydim/contact/ccd.hpp>
#include <anydim/contact/distance.hpp>
#include <anydim/contact/mesh_primitives.hpp>
#include <anydim/contact/primitives.hpp>
