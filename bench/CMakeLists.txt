# Each bench/*.cpp is one benchmark program; always -O3 -DNDEBUG whatever the build type.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_b ${_benches})
  get_filename_component(_n ${_b} NAME_WE)
  anydim_program(${_n} ${_b})
  target_compile_options(${_n} PRIVATE -O3 -DNDEBUG)
  target_include_directories(${_n} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()

# ---- benchmarks as tests (label `examples`): `ctest -L examples` ------------------------------------
# Each benchmark runs with --quick --reps 1 through examples/check_results.cmake; only its ERROR
# columns are asserted (residuals, FD errors, convergence orders, errors against references), never
# its times. The reason for every bound is beside it; cmake/AnydimProgramTests.cmake has the syntax.
if(BUILD_TESTING OR ANYDIM_BUILD_TESTS)
  include(AnydimProgramTests)

  anydim_program_test(bench_closest_point
    ARGS --reps 1
    CHECKS
      # every backend finds the brute-force closest point: the same point-triangle formula, so equal
      # up to round-off (0 measured) -- a missed triangle in a bucket list shows as O(h) = 1.6e-2
      "n64_**_max_error<=1e-12"
    TIMEOUT 60)

  anydim_program_test(bench_contact_ccd
    ARGS --reps 1
    CHECKS
      # tight inclusion is conservative: no missed or late collision in any family (exact answers)
      "**_ti_false_negatives==0"
      "**_ti_late==0"
      # near misses and parallel negatives are 2^-10 ~ 1e-3 apart, far above the tightness bound
      # sqrt(3) (delta + 3 eps + J_t tau) <= 2e-4 on these coordinates: a hit there is a bug
      "near_miss_ti_false_positives==0"
      "parallel_ti_false_positives==0"
    TIMEOUT 120)

  anydim_program_test(bench_contact
    ARGS --reps 1
    CHECKS
      # the contact stage keeps the mesh intersection free after every frame (CGAL exact predicates),
      # and no cloth vertex ever gets inside the tet ball (it does without contact: the check is live)
      "n16_max_intersections==0"
      "n16_max_inside_ball_on==0"
      "n16_max_inside_ball_off>0"
      # the spatial hash finds the same candidate pairs as the BVH, so the run is the same
      "n16_hash_same_pairs==1"
      # the rod pile and the shell on the rod grid: intersection free after every frame as well
      "pile_max_intersections==0"
      "shell_rods_max_intersections==0"
    TIMEOUT 240)

  anydim_program_test(bench_connect
    ARGS --reps 1
    CHECKS
      # central differences with h = 1e-6: truncation O(h^2) and round-off eps E / h ~ 1e-10
      # relative (3e-11 .. 3e-10 measured, "~1e-9 expected"); a wrong derivative term is O(1e-2 .. 1)
      "**_fd_error<=1e-7"
    TIMEOUT 60)

  anydim_program_test(bench_curlflow_interp
    ARGS --reps 1
    CHECKS
      # Table 13.5: multilinear and Curl-Flow N = 2 are second order (2D 32 -> 64: 1.99 / 2.00
      # measured; 3D 8 -> 16, still pre-asymptotic: 1.82 / 1.89)
      "2d_field0_N2_n64_order_multilinear>=1.9"
      "2d_field0_N2_n64_order_curlflow>=1.9"
      "3d_field0_N2_n16_order_curlflow>=1.7"
      # Curl-Flow N = 2 is as accurate as multilinear on the same data (CF / ML 1.001 in 2D at 64^2,
      # 1.016 in 3D at 16^3; the wall ramps cost a little at coarse n)
      "2d_field0_N2_n64_ratio_curlflow_over_multilinear<=1.05"
      "3d_field0_N2_n16_ratio_curlflow_over_multilinear<=1.1"
      # cost-table errors (2D 128^2): second order at h = 1/128, 6.0e-4 measured for both
      "2D_Curl-Flow_N_2_linf_error_n128<=1e-3"
      "2D_multilinear_linf_error_n128<=1e-3"
    FILES curlflow_interp.csv
    FIXTURES_SETUP curlflow_interp_csv
    TIMEOUT 60)

  # plot_error_time draws bench_curlflow_interp's CSV (the fixture above)
  anydim_program_test(plot_error_time
    ARGS ${CMAKE_BINARY_DIR}/program_tests/bench_curlflow_interp/curlflow_interp.csv
         ${CMAKE_BINARY_DIR}/program_tests/plot_error_time/curlflow_interp.png
    CHECKS
      "panels==2" # 2D and 3D
      "points==10" # 5 interpolants per dimension
      "2D_points==5"
      "3D_points==5"
    FILES curlflow_interp.png
    FIXTURES_REQUIRED curlflow_interp_csv
    TIMEOUT 60)

  anydim_program_test(bench_elastic
    ARGS --reps 1
    CHECKS
      # error vs a converged run (Newton 1e-8) as max vertex distance / model size. Newton stops at
      # max |step| <= tol x model size, so the error of a few frames is ~tol: bound 10 x tol
      # (tol 1e-5: rod 3.6e-8 (4 frames), shell 4.8e-6 .. 4.6e-9 (1 frame), solid 2e-10 (4 frames)
      # measured; `*` does not cross '_', so the shell's _tol rows are checked below with theirs)
      "rod200_*_rel_error_vs_reference<=1e-4"
      "shell6144_*_rel_error_vs_reference<=1e-4"
      "solid600_*_rel_error_vs_reference<=1e-4"
      "shell6144_*_tol1e-04_rel_error_vs_reference<=1e-3" # 1.4e-5 measured
      "shell6144_*_tol1e-03_rel_error_vs_reference<=1e-2" # 2.8e-4 measured
    TIMEOUT 180)

  anydim_program_test(bench_interpolants
    ARGS --reps 1
    CHECKS
      # Curl-Flow N = 2 reproduces the same discretely divergence-free data as accurately as
      # multilinear ("err x multilinear": 1.01 in 2D at 64^2, 1.06 in 3D at 32^3)
      "2d_n64_curl_flow_N2_error_ratio<=1.1"
      "3d_n32_curl_flow_N2_error_ratio<=1.2"
      # second order: L-inf interior errors 2.8e-3 (2D, h = 1/64), 2.2e-2 (3D, h = 1/32), about
      # 0.3 (2 pi h)^2 and 0.6 (2 pi h)^2; bound (2 pi h)^2 = 9.6e-3 / 3.9e-2
      "2d_n64_curl_flow_N2_linf_interior<=9.6e-3"
      "3d_n32_curl_flow_N2_linf_interior<=3.9e-2"
      "2d_n64_multilinear_linf_interior<=9.6e-3"
    FILES bench_interpolants.png bench_interpolants.csv
    TIMEOUT 60)

  anydim_program_test(bench_kernel_stencil
    ARGS --reps 1
    CHECKS
      # B-spline approximation of a smooth field is O(h^2) for every N: bound (2 pi h)^2 with a unit
      # constant, 6.0e-4 at h = 1/256 (2D: 1.5e-4 .. 2.0e-4 measured) and 9.6e-3 at h = 1/64 (3D:
      # 3.1e-3 .. 4.7e-3)
      "2d_*_linf_error<=6.0e-4"
      "3d_*_linf_error<=9.6e-3"
    TIMEOUT 60)

  anydim_program_test(bench_mesh
    ARGS --reps 1
    CHECKS
      # exact counts: faces / edges as the sort baseline, Euler characteristic 1, 12 n^2 boundary
      # triangles, no validation problems, the VTU reads back the same simplices
      "**_error==0"
    TIMEOUT 60)

  anydim_program_test(bench_symmetric_eigen
    ARGS --reps 1
    CHECKS
      # backward stable (Golub and Van Loan 2013, §8.3): |Q^T A Q - Lambda| and |Q^T Q - I| are
      # O(n eps) (0.4 .. 3.5 n eps measured); 8 n eps as in tests/core/test_symmetric_eigen.cpp
      "**_backward_error_over_n_eps<=8"
      "**_orthogonality_over_n_eps<=8"
      # the same function of the same spectrum as the Eigen-based projection: within both solvers'
      # backward errors, 16 n eps |A| at n = 51 = 1.8e-13 (2.4e-14 measured); PSD input unchanged
      "indefinite_**_projection_difference<=1.8e-13"
      "psd_**_projection_difference==0"
    TIMEOUT 60)

  anydim_program_test(bench_poisson
    ARGS --reps 1
    CHECKS
      "**_converged==1" # every method reached its tolerance
      # the tolerance reached: relative residual 1e-6 (MGPCG double / mixed, Eigen CG), 1e-5 for
      # float MGPCG (float's round-off floor), CHOLMOD at round-off (1e-15 measured)
      "**_mgpcg_double_**_relative_residual<=1e-6"
      "**_mgpcg_mixed_**_relative_residual<=1e-6"
      "**_eigen_cg_**_relative_residual<=1e-6"
      "**_mgpcg_float_**_relative_residual<=1e-5"
      "**_cholmod_supernodal_relative_residual<=1e-12"
      # error against the reference: at most kappa x residual; 2e-7 .. 1.1e-5 measured at residual
      # 1e-6, 3e-5 .. 1.8e-4 at 1e-5 (float): bounds 100 x residual
      "**_mgpcg_double_**_relative_error<=1e-4"
      "**_mgpcg_mixed_**_relative_error<=1e-4"
      "**_eigen_cg_**_relative_error<=1e-4"
      "**_mgpcg_float_**_relative_error<=1e-3"
    TIMEOUT 120)

  anydim_program_test(bench_projection
    ARGS --reps 1
    CHECKS
      # both solvers reach the 1e-8 relative residual asked (3.6e-9 .. 9.97e-9 measured)
      "*_*_mgpcg_residual<=1e-8"
      "*_*_iccg_residual<=1e-8"
      # multigrid: iterations independent of n (9 .. 16 measured; IC-CG 126 .. 261)
      "*_*_mgpcg_iterations<=30"
      # divergence left, |r_i| / h: at most 6e-5 measured, against O(1/h) = 32 .. 64 of the random
      # field before the solve
      "*_*_mgpcg_max_divergence<=1e-3"
      "*_*_iccg_max_divergence<=1e-3"
    TIMEOUT 120)

  anydim_program_test(bench_psi_construction
    ARGS --reps 1
    CHECKS
      # curl psi reproduces the (projected to 1e-10) fluxes: sweep and Silberman exactly up to the
      # input's divergence (6e-12 / 1e-11 measured); the vector Poisson solves (1e-6 relative
      # residual) to ~5e-7
      "n*_ours_flux_error<=1e-9"
      "n*_silberman_flux_error<=1e-9"
      "n*_coupled_flux_error<=1e-5"
      "n*_componentwise_flux_error<=1e-5"
      # the Coulomb-gauge potential is unique: every method finds ours to its solver tolerance
      # (1.2e-7 .. 1.4e-6 measured at 1e-6)
      "n*_*_potential_difference<=1e-5"
      "n*_gauge_iterations<=30" # multigrid-preconditioned gauge: 8 / 9 measured
    TIMEOUT 120)

  anydim_program_test(bench_smoke_step
    ARGS --reps 1
    CHECKS
      # projection to 1e-10 relative residual: 1.4e-9 left, 1e-6 is still 7 orders below an
      # unprojected step's O(1/h)
      "max_divergence_*<=1e-6"
      "max_divergence_curlflow_exact<=1e-6"
      # §13.3: particles halted at the sphere, direct per exact-boundary Curl-Flow >= 20, the
      # obstacle_flow headline (198 vs 0 measured over 3 steps)
      "halted_ratio_direct_over_curlflow_exact>=20"
      "halted_curlflow_exact<halted_direct"
      "projection_iterations_per_step_*<=30" # MGPCG, 11 measured
    TIMEOUT 180)
endif()

# bench_scenes reads the shipped scene files
if(TARGET bench_scenes)
  target_compile_definitions(bench_scenes PRIVATE ANYDIM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
endif()
