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
