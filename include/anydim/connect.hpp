#pragma once
// Umbrella header of the connect module: sides and frames, point and curve connections with
// incremental angles, classification of a tagged mesh and the model builder (thesis ch. 5; docs/design.md
// §1.7). Not included: connect/classify_json.hpp (the connection list as JSON; parses nlohmann/json.hpp).
#include <anydim/connect/build.hpp>
#include <anydim/connect/classify.hpp>
#include <anydim/connect/connection_kinds.hpp>
#include <anydim/connect/curve_connection.hpp>
#include <anydim/connect/edge_normal_side.hpp>
#include <anydim/connect/frame.hpp>
#include <anydim/connect/hard_constraint.hpp>
#include <anydim/connect/mesh_scene.hpp>
#include <anydim/connect/point_connection.hpp>
#include <anydim/connect/rod_side.hpp>
#include <anydim/connect/side_concepts.hpp>
#include <anydim/connect/side_variants.hpp>
#include <anydim/connect/simplex_side.hpp>
#include <anydim/connect/vertex_normal_side.hpp>
