#pragma once
// Umbrella header of the particles module: seeding, tracing through any VelocityField, distribution
// metrics (and, from the fluid side, emitters, collision policies and splatting).
#include <anydim/particles/collision.hpp>
#include <anydim/particles/emitter.hpp>
#include <anydim/particles/metrics.hpp>
#include <anydim/particles/seeding.hpp>
#include <anydim/particles/splat.hpp>
#include <anydim/particles/tracing.hpp>
