#pragma once
// Umbrella header of the baseline module (what Curl-Flow is measured against).
#include <anydim/baseline/mac_multilinear.hpp>
