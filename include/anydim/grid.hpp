#pragma once
// Umbrella header of the grid module.
#include <anydim/grid/exterior_derivative.hpp>
#include <anydim/grid/field.hpp>
#include <anydim/grid/form.hpp>
#include <anydim/grid/lattice.hpp>
#include <anydim/grid/mac.hpp>
#include <anydim/grid/orientation.hpp>
