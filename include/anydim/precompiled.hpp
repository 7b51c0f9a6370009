#pragma once
// Every common instantiation of the optional static library anydim::precompiled: the elastic half
// (anydim/precompiled/elastic.hpp) and the fluid half (anydim/precompiled/fluid.hpp). Include only
// the half a TU uses to keep its parse time down.
#include <anydim/precompiled/elastic.hpp>
#include <anydim/precompiled/fluid.hpp>
