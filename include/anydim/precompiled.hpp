#pragma once
// Every common instantiation of the optional static library anydim::precompiled
// (anydim/precompiled/elastic.hpp).
#include <anydim/precompiled/elastic.hpp>
