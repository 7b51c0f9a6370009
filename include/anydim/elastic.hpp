#pragma once
// Umbrella header of the elastic module: dual numbers, the simplex element over K and its
// densities, hinge bending, discrete elastic rods, rod frames, the model container and the scene
// builder (thesis ch. 4; docs/design.md §1.6).
#include <anydim/elastic/density.hpp>
#include <anydim/elastic/density_concepts.hpp>
#include <anydim/elastic/discrete_elastic_rod.hpp>
#include <anydim/elastic/dual.hpp>
#include <anydim/elastic/energy_concepts.hpp>
#include <anydim/elastic/from_mesh.hpp>
#include <anydim/elastic/hinge.hpp>
#include <anydim/elastic/material.hpp>
#include <anydim/elastic/model.hpp>
#include <anydim/elastic/projection.hpp>
#include <anydim/elastic/rod_frames.hpp>
#include <anydim/elastic/scene.hpp>
#include <anydim/elastic/simplex_element.hpp>
