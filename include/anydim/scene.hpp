#pragma once
// Scene files (docs/scene_format.md): checked JSON reading with JSON-pointer errors
// (scene/json_node.hpp), materials and meshes (scene/meshes.hpp), vertex selections
// (scene/selection.hpp), the whole file as a SceneSpec (scene/scene_file.hpp) and its simulation
// (scene/simulation.hpp). Not in the precompiled header: only TUs that read scene files parse
// nlohmann/json.hpp.
#include <anydim/scene/json_node.hpp>
#include <anydim/scene/meshes.hpp>
#include <anydim/scene/scene_file.hpp>
#include <anydim/scene/selection.hpp>
#include <anydim/scene/simulation.hpp>
