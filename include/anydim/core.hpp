#pragma once
// Umbrella header of the core module.
#include <anydim/core/dimension.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/core/parallel.hpp>
#include <anydim/core/scalar.hpp>
#include <anydim/core/timer.hpp>
#include <anydim/core/vec.hpp>
#include <anydim/core/velocity_field.hpp>
