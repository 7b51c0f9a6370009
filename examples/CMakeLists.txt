# Each examples/*.cpp is one runnable program (one scene or experiment).
file(GLOB _examples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_e ${_examples})
  get_filename_component(_n ${_e} NAME_WE)
  anydim_program(${_n} ${_e})
  target_include_directories(${_n} PRIVATE ${PROJECT_SOURCE_DIR}/bench)
endforeach()

# ---- examples as tests (label `examples`): `ctest -L examples` --------------------------------------
# Each program runs in its --quick mode through examples/check_results.cmake, which fails on a crash,
# a non-finite number printed or written, or a failed check of its headline figures (the reason for
# every tolerance is beside it). cmake/AnydimProgramTests.cmake has the syntax.
if(BUILD_TESTING OR ANYDIM_BUILD_TESTS)
  include(AnydimProgramTests)

  anydim_program_test(obstacle_flow
    CHECKS
      # headline (thesis §13.3): direct (halt) collisions per Curl-Flow collision >= 20 in every scene
      # with the exact obstacle surface (measured 139 disk, 132 smooth, 40 jagged, 610 sphere)
      "disk_collision_ratio_direct_over_curlflow>=20"
      "smooth_collision_ratio_direct_over_curlflow>=20"
      "jagged_collision_ratio_direct_over_curlflow>=20"
      "sphere_collision_ratio_direct_over_curlflow>=20"
      # disk-ls ramps to the marching-squares polygon of the level set, not the true disk, so particles
      # may still touch the disk: only a clear improvement is asserted (7.7 measured)
      "disk-ls_collision_ratio_direct_over_curlflow>=3"
      # Curl-Flow's velocity is an exact curl: pointwise divergence at round-off (0 / 1e-16 measured,
      # in units of max|u|/h); 1e-12 leaves room for O(1) Jacobian entries summed in any order
      "*_Curl-Flow_max_divergence<=1e-12"
      # the contrast that makes the probe meaningful: multilinear interpolation is not pointwise
      # divergence free (0.32 .. 1.1 measured)
      "*_direct__halt__max_divergence>=0.1"
    FILES obstacle_disk.png obstacle_sphere.png obstacle_sphere_curlflow.ply
    TIMEOUT 120)

  anydim_program_test(anydim_demo
    CHECKS
      # Part 1 headline: collisions direct (halt) / Curl-Flow >= 20 (46 disk, 610 sphere measured)
      "disk_collision_ratio_direct_over_curlflow>=20"
      "sphere_collision_ratio_direct_over_curlflow>=20"
      "*_Curl-Flow_max_divergence<=1e-12" # exact curl: round-off only (0 / 1e-16 measured)
      # Part 2: the static field is discretely divergence free (curl of a potential: round-off,
      # 1.5e-16 / 3.6e-16), Curl-Flow pointwise divergence-free too, multilinear / monotone cubic not
      "2d_discrete_divergence<=1e-12"
      "3d_discrete_divergence<=1e-12"
      "2d_curl_flow_N2_max_divergence<=1e-12"
      "3d_curl_flow_N2_max_divergence<=1e-12"
      "2d_multilinear_max_divergence>=0.1" # 0.87 measured: O(1) in units of max|u|/h
      # uniformity after 100 frames (Fig. 10.2): Curl-Flow stays near Poisson (var/mean 0.59
      # measured, 1 = uniformly random), multilinear clusters (20.4)
      "2d_curl_flow_N2_f100_variance_to_mean<=1.5"
      "2d_curl_flow_N2_f100_variance_to_mean<2d_multilinear_f100_variance_to_mean"
    FILES anydim_demo_2d_particles.png anydim_demo_3d_slab.png
    TIMEOUT 120)

  anydim_program_test(connect_toy_ball
    ARGS --frames 0
    CHECKS
      # the program's own verdicts (Fig. 6.1): coupled "stands" = ball centre above 80 % of its start
      # height (0.98 measured at 0.75 s), uncoupled "collapsed" = below 2 ball radii, 0.2 m (0.083:
      # the ball lies on the ground from ~0.5 s on)
      "coupled_ball_z_end_over_start>=0.8"
      "uncoupled_ball_z_end<=0.2"
      # the coupled toy keeps its built-in lean (8 deg: ball 3 cm off its attachment); the buckled
      # spring of a too soft wire reached 55 deg (connect_toy_scene.hpp)
      "coupled_tilt_end_deg<=20"
      "coupled_connections==2" # rod-shell foot, rod-solid top
    TIMEOUT 120)

  anydim_program_test(connect_continuity
    ARGS --frames 0
    CHECKS
      # Fig. 6.8: the tip trajectories of the shell and of both mixed plates within 2 % of the pure
      # solid's largest deflection (0.2 %, 0.3 %, 1.7 % measured)
      "shell_trajectory_deviation<=0.02"
      "solid_shell_trajectory_deviation<=0.02"
      "shell_solid_trajectory_deviation<=0.02"
      # the static tip sags (gravity): the calibration divides by it
      "solid_static_tip<-0.001"
    TIMEOUT 60)

  anydim_program_test(connect_frisbee
    ARGS --frames 0
    CHECKS
      # Fig. 6.3, bare shell: limp, the free rim arcs hang between the held arcs (-0.113 m measured)
      "shell_rim_z_min<=-0.05"
      # uncoupled rim (tent pole in a sleeve): it holds the boundary (no sag: -0.4 mm measured) ...
      "uncoupled_rim_rim_z_min>=-0.005"
      # ... and lifts the cloth's sag a little, but its rotation does nothing: no cloth above the rim
      "uncoupled_rim_cloth_z_max<=0"
      "uncoupled_rim_centre_z>shell_centre_z"
      # coupled rim: its rotation bulges the cloth, every cloth vertex above the rim plane (min
      # +7 mm, centre +11 mm measured at 1.5 s; 13.6 mm after the full 7 s)
      "coupled_rim_cloth_z_min>=0"
      "coupled_rim_centre_z>=0.005"
      "coupled_rim_centre_z>uncoupled_rim_centre_z"
    TIMEOUT 120)

  anydim_program_test(connect_didactic
    ARGS --frames 0
    CHECKS
      # curve connections on: a stiff hinge holds the free part (drops of 0.1 .. 3 mm measured) ...
      "curve_rod_shell_drop_on<=0.01"
      "curve_rod_solid_drop_on<=0.01"
      "curve_shell_solid_drop_on<=0.01"
      "curve_shell_shell_drop_on<=0.01"
      "curve_solid_solid_drop_on<=0.01"
      # ... off: a free hinge, the part swings down (0.18 .. 0.51 m after 0.6 s)
      "curve_rod_shell_drop_off>=0.1"
      "curve_rod_solid_drop_off>=0.1"
      "curve_shell_solid_drop_off>=0.1"
      "curve_shell_shell_drop_off>=0.1"
      # point connections: the energies (twist / bending) hold better than a ball joint
      "point_rod_rod_drop_on<point_rod_rod_drop_off"
      "point_rod_shell_drop_on<point_rod_shell_drop_off"
      "point_rod_solid_drop_on<point_rod_solid_drop_off"
      "point_shell_shell_drop_on<point_shell_shell_drop_off"
      "point_shell_solid_drop_on<point_shell_solid_drop_off"
      "point_solid_solid_drop_on<point_solid_solid_drop_off"
    TIMEOUT 60)

  anydim_program_test(connect_fig22
    ARGS --frames 0
    CHECKS
      # Fig. 2.2: with the energies the scripted tet's rotation (180 deg in 1 s) turns the whole
      # object, lagging by a few degrees (176.7 measured); without them nothing is transmitted
      # (ball joints / hinges: -0.4 deg)
      "on_box_roll_deg>=150"
      "off_box_roll_deg<=10"
      "off_box_roll_deg>=-10"
      # the automatic classification finds the connection types built into the object
      "count_rod-rod_point==2"
      "count_rod-solid_point==2"
      "count_shell-solid_surface==1"
      "count_solid-solid_curve==1"
    TIMEOUT 60)

  anydim_program_test(dynamic_uniformity
    CHECKS
      # Fig. 13.3 / 13.4: empty sub-cells of Curl-Flow at most 1/5 of bilinear's (0 vs 10 measured
      # at frame 60, 0 vs 6 at frame 150) ...
      "empty_ratio_curlflow_over_bilinear<=0.2"
      # ... and the bilinear run must show the defect, or the ratio says nothing
      "empty_bilinear>=3"
      "variance_over_mean_curlflow<variance_over_mean_bilinear" # 0.96 vs 1.84 measured
      "particles>=20000" # blue noise, ~7 per sub-cell of 3600 sub-cells (29612)
    FILES dynamic_uniformity_histogram.csv
    TIMEOUT 60)

  anydim_program_test(smoke_plume
    CHECKS
      # projection to 1e-10 relative residual (fluid/projection.hpp): ~1e-9 left (7e-10 / 9e-10
      # measured), 1e-6 is still 7 orders below an unprojected step's O(1/h)
      "*_*_max_divergence_after_projection<=1e-6"
      # the emitters ran (4696 particles 2D, 69757 3D), and both interpolants advect the same ones
      "2d_trilinear_particles>=1000"
      "3d_trilinear_particles>=10000"
      "2d_curlflow_particles==2d_trilinear_particles"
      "3d_curlflow_particles==3d_trilinear_particles"
    TIMEOUT 120)

  anydim_program_test(elastic_cantilever_rod
    CHECKS
      # a heavy elastica far beyond the linear range: w L^3 / EI = 0.59 N/m x 0.125 m^3 / 4.0e-3
      # N m^2 = 18 (the linear w L^4 / 8 EI would be 1.15 m, more than L); the default 4 s run
      # settles at 0.405 m = 0.81 L. After the quick 1 s (damped) the tip is most of the way there
      # (0.354 m), and it can never drop by more than the rod's length 0.5 m (inextensible up to a
      # tiny stretch)
      "tip_drop_m>=0.3"
      "tip_drop_m<=0.5"
    TIMEOUT 60)

  anydim_program_test(elastic_draping_shell
    CHECKS
      # the 0.6 m square hangs from two corners of one edge: the free edge ends up at most one side
      # length below (membrane strain under its own weight ~0.2 %: E t = 1e3 N/m against rho t g L
      # = 1.8 N/m), and after 0.5 s (free fall would be 1.2 m) it has swung most of the way down
      # (-0.562 m measured)
      "lowest_z_m>=-0.65"
      "lowest_z_m<=-0.4"
    TIMEOUT 60)

  anydim_program_test(elastic_falling_block
    CHECKS
      # the block fell 0.1 m (impact speed sqrt(2 g 0.1) = 1.4 m/s) and came to rest on the ground
      # within 1 s (mass damping 1/s): speeds a few 1e-4 m/s measured
      "max_speed_end<=0.05"
      # resting on the ground, lowest vertex at z = 0 up to the penalty's depth: k = 1e4 / s^2 per
      # unit vertex mass, and a bottom vertex carries the ~10x heavier column above it, so ~10 g / k
      # = 1 cm (1.18 cm measured); 3 cm, a fifth of the block's height, still rests on the ground
      "lowest_z_end<=0.005"
      "lowest_z_end>=-0.03"
    TIMEOUT 60)

  anydim_program_test(mesh_tool
    CHECKS
      "frisbee_problems==0" # check_mesh finds nothing wrong in either generated scene
      "sandwich_problems==0"
      "frisbee_triangle_count==512" # Table 6.1's frisbee: 512 shell faces, a 64-edge rod rim
      "frisbee_edge_tagged==64"
      "sandwich_triangle_components==2" # two stiff interior layers
      "sandwich_tet_components==1"
    FILES frisbee.vtu sandwich.vtu
    TIMEOUT 60)
endif()
