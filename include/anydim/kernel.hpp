#pragma once
// Umbrella header of the kernel module.
#include <anydim/kernel/bspline.hpp>
#include <anydim/kernel/kernel_concepts.hpp>
#include <anydim/kernel/stencil.hpp>
