#pragma once
// Umbrella header of the fluid module: the MAC-grid smoke solver (thesis Algorithm 1, §9.1-9.4,
// ch. 10, §13.3) with its solids (node-based level sets, cut cells) and particle stage.
#include <anydim/fluid/advection.hpp>
#include <anydim/fluid/extrapolation.hpp>
#include <anydim/fluid/forces.hpp>
#include <anydim/fluid/interpolant_builder.hpp>
#include <anydim/fluid/projection.hpp>
#include <anydim/fluid/smoke_solver.hpp>
#include <anydim/fluid/stage_report.hpp>
#include <anydim/grid/cut_cell.hpp>
#include <anydim/grid/level_set.hpp>
#include <anydim/grid/level_set_concepts.hpp>
#include <anydim/grid/level_set_shapes.hpp>
