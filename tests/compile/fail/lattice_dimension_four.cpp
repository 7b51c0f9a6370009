// EXPECT: GridDimension
// Lattice<4> is rejected by the GridDimension concept, which the diagnostic names.
#include <anydim/grid/lattice.hpp>

anydim::Lattice<4> lattice;
