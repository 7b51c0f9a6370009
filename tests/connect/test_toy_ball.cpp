// The toy ball of thesis Fig. 6.1 on a coarse mesh (examples/connect_toy_scene.hpp, the scene of
// scenes/toy_ball.json): with the point-connection energies the toy stands on its platform,
// without them (ball joints at the spring's foot and top) the ball collapses to the ground.
#include "../../examples/connect_toy_scene.hpp"

#include <doctest/doctest.h>

#include <numbers>

using namespace anydim;
using namespace anydim::scenes;

TEST_CASE("toy ball: stands with its point-connection energies, collapses without them") {
  ToyBallParameters p;
  p.rod_edges = 72; // 12 edges per turn (the example: 203); disk 4 x 4 cells; ball 2 x 2 x 2 cubes
  p.disk_cells = 4;
  p.ball_cells = 2;
  const ToyBall toy = make_toy_ball(p);
  const int frames = 80; // 0.8 s
  double z0 = 0, tilt0 = 0, z[2] = {0, 0}, tilt[2] = {0, 0};
  for (int coupled = 0; coupled < 2; ++coupled) {
    auto cm = toy_ball_model(toy, p, coupled != 0);
    REQUIRE(cm.connections.connections.size() == 2); // rod-shell (foot) and rod-solid (top), point
    ImplicitEuler sim(cm.model, toy_ball_options());
    z0 = toy_ball_centre(sim.dofs(), toy.ball).z();
    tilt0 = toy_ball_tilt(sim.dofs(), toy); // measured 0 deg on this mesh (5 deg on the example's)
    for (int f = 0; f < frames; ++f)
      sim.step();
    z[coupled] = toy_ball_centre(sim.dofs(), toy.ball).z();
    tilt[coupled] = toy_ball_tilt(sim.dofs(), toy);
  }
  MESSAGE("ball centre start z " << z0 << ", tilt " << tilt0 * 180 / std::numbers::pi
                                 << " deg; after 0.8 s: coupled z " << z[1] << " (tilt "
                                 << tilt[1] * 180 / std::numbers::pi << " deg), uncoupled z " << z[0]
                                 << " (tilt " << tilt[0] * 180 / std::numbers::pi << " deg)");
  // coupled: the spring carries the ball (static compression ~1.3 mm of a 34 cm high centre;
  // measured z 0.3353 of 0.342 at 0.8 s, the bound 0.9 z0 leaves room for the bounce) and stays
  // upright: the lean grows by less than 10 deg (measured 0.9 deg: the joints' and the platform's
  // static deflection; the buckled spring of E = 1e10 leaned 55 deg by 0.5 s)
  CHECK(z[1] > 0.9 * z0);
  CHECK(tilt[1] - tilt0 < 10 * std::numbers::pi / 180);
  // uncoupled: the toy falls over; by 0.8 s the ball is below half its start height and the
  // foot-to-ball line leans by more than 30 degrees (measured z 0.095, 58 deg: ball on the ground)
  CHECK(z[0] < 0.5 * z0);
  CHECK(tilt[0] > 30 * std::numbers::pi / 180);
}
