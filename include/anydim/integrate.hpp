#pragma once
// Umbrella header of the integrate module: implicit Euler with Newton on the incremental potential,
// linear solvers, contact with a ground plane (thesis eq. 4.2, §5.3; docs/design.md §1.8), and
// checkpoints that resume a run bit for bit.
#include <anydim/integrate/checkpoint.hpp>
#include <anydim/integrate/implicit_euler.hpp>
#include <anydim/integrate/linear_solver.hpp>
