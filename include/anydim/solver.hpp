#pragma once
// Umbrella header of the solver module: linear-solver concepts, CG, preconditioners, sparse
// direct adapters (CHOLMOD / SPQR with SuiteSparse, Eigen LDLT always), lattice Poisson problems
// and multigrid-preconditioned CG.
#include <anydim/solver/conjugate_gradient.hpp>
#include <anydim/solver/lattice_poisson.hpp>
#include <anydim/solver/linear_operator.hpp>
#include <anydim/solver/mgpcg.hpp>
#include <anydim/solver/preconditioners.hpp>
#include <anydim/solver/solver_concepts.hpp>
#include <anydim/solver/sparse_direct.hpp>
