#pragma once
// Curl-Flow on uniform grids (thesis ch. 10-12): potential recovery by parallel sweeping, the 3D
// boundary fix and Coulomb gauge, and the divergence-free B-spline interpolant with exact walls.
#include <anydim/curlflow/boundary.hpp>
#include <anydim/curlflow/extrapolate.hpp>
#include <anydim/curlflow/gauge.hpp>
#include <anydim/curlflow/interpolant.hpp>
#include <anydim/curlflow/projection.hpp>
#include <anydim/curlflow/reconstruction_concepts.hpp>
#include <anydim/curlflow/sweep.hpp>
