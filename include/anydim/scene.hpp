#pragma once
// Scene files: checked JSON reading with JSON-pointer errors (scene/json_node.hpp). Not in the
// precompiled header: only TUs that read scene files parse nlohmann/json.hpp.
#include <anydim/scene/json_node.hpp>
#include <anydim/scene/meshes.hpp>
