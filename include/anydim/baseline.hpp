#pragma once
// Umbrella header of the baseline module (what Curl-Flow is measured against).
#include <anydim/baseline/curl_noise_concepts.hpp>
#include <anydim/baseline/curl_noise_ramp.hpp>
#include <anydim/baseline/mac_multilinear.hpp>
#include <anydim/baseline/monotone_cubic.hpp>
#include <anydim/baseline/ramp.hpp>
