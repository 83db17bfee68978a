find_package(doctest REQUIRED)
add_executable(mpstopo_tests
  test_cantilever.cpp
  test_cell_surface.cpp
  test_conservation.cpp
  test_domain_shapes.cpp
  test_dynamic.cpp
  test_elastica.cpp
  test_kernels.cpp
  test_length_scale.cpp
  test_load_cases.cpp
  test_load_cases_3d.cpp
  test_main.cpp
  test_solid_view.cpp
  test_solve_3d.cpp
  test_model_3d.cpp
  test_optimizer.cpp
  test_optimizer_3d.cpp
  test_outline.cpp
  test_patch.cpp
  test_robustness.cpp
  test_scene.cpp
  test_settings_keys.cpp
  test_static.cpp
  test_supports.cpp
  test_surface_correction.cpp
  test_symmetry.cpp
  test_tangent.cpp
  test_vtk_files.cpp
  test_multilevel_preconditioner.cpp
  test_stage_solves.cpp
  test_design_quality.cpp
  test_design_quality_3d.cpp
)
# GCC 12's false positive in its own AVX-512 headers at -O1 (bug 105593, the sanitizer build) in
# Eigen's eigenvalue solvers, as in engine/CMakeLists.txt.
set_source_files_properties(test_supports.cpp PROPERTIES COMPILE_OPTIONS -Wno-uninitialized)
target_include_directories(mpstopo_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(mpstopo_tests PRIVATE MPSTOPO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(mpstopo_tests PRIVATE mpstopo::io mpstopo_calculix mpstopo_reference mpstopo_design_metrics mpstopo_cantilever_3d mpstopo_options doctest::doctest PNG::PNG)
# One CTest test per doctest test case, so ctest reports and times each and can run them in
# parallel. Cases in the doctest test suite "slow" (decorator `* doctest::test_suite("slow")`) take
# minutes under the sanitizers, and those in "optimised_only" assert what only the optimised build
# reaches; their labels let the sanitizer run leave them out (no comma in such a test's name: the
# label discovery splits at it; no semicolon in any name: CTest splits the case in two). A
# discovered test that runs no doctest case (its name filter matched nothing) fails.
include(doctest)
doctest_discover_tests(mpstopo_tests TEST_PREFIX "unit: " ADD_LABELS 1
                       PROPERTIES FAIL_REGULAR_EXPRESSION "test cases: *0 [|]")
add_test(NAME slow_labels
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/labels_test.sh $<TARGET_FILE:mpstopo_tests> ${PROJECT_BINARY_DIR})
# The sanitizer build leaves out the CLI test's whole design of Case 1 (--sanitized), 20 s
# there; the release build runs it.
add_test(NAME mpstopo_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:mpstopo>
                 ${PROJECT_SOURCE_DIR}/scenes ${CMAKE_CURRENT_BINARY_DIR}/cli_work
                 $<$<BOOL:${MPSTOPO_SANITIZE}>:--sanitized>)
# Interrupted, killed and resumed runs, used folders, bad input (issue 9); and every output file
# against a full device (a tmpfs mount: root or a user namespace, else skipped). Whole runs of the
# program, many of them: labelled slow, so that the sanitizer build leaves them out (its unit
# tests cover the checkpoint and the output files).
add_test(NAME robustness
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/robustness_test.sh $<TARGET_FILE:mpstopo>
                 ${PROJECT_SOURCE_DIR}/scenes ${CMAKE_CURRENT_BINARY_DIR}/robustness_work)
add_test(NAME full_device
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/full_device_test.sh $<TARGET_FILE:mpstopo>
                 ${CMAKE_CURRENT_BINARY_DIR}/full_device_work)
# The output files opened with readers mpstopo did not write (VTK, ezdxf): skipped without them.
add_test(NAME outputs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/outputs_test.sh $<TARGET_FILE:mpstopo> ${PROJECT_SOURCE_DIR})
set_tests_properties(outputs PROPERTIES SKIP_RETURN_CODE 77)
# Every scene of scenes/ as a user runs it; the paper's Case 2 designs cross-evaluated by CalculiX
# NLGEOM (skipped without ccx, a failure in CI). Whole runs: slow.
add_test(NAME scenes
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scenes_test.sh $<TARGET_FILE:mpstopo> ${PROJECT_SOURCE_DIR}/scenes
                 ${CMAKE_CURRENT_BINARY_DIR}/scenes_work)
set_tests_properties(robustness full_device scenes PROPERTIES LABELS slow)
# The PETSc backend on 1 to 4 MPI ranks against the engine (built with PETSc only).
if(MPSTOPO_HAVE_PETSC AND MPSTOPO_MPIRUN)
  add_test(NAME distributed
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/distributed_test.sh $<TARGET_FILE:mpstopo> ${MPSTOPO_MPIRUN}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/distributed_work)
  # 30 s here; each run inside has its own limit, and a hang must not hold CI for ctest's 1500 s.
  set_tests_properties(distributed PROPERTIES TIMEOUT 600)
  # The installed package's distributed face, built into an outside project and run on 2 ranks.
  if(MPSTOPO_INSTALL)
    add_test(NAME install_distributed
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_distributed_test.sh ${PROJECT_BINARY_DIR}
                     ${PROJECT_SOURCE_DIR} ${MPSTOPO_MPIRUN} ${CMAKE_CURRENT_BINARY_DIR}/install_distributed_work)
    set_tests_properties(install_distributed PROPERTIES TIMEOUT 600)
  endif()
endif()
# The studies' programs (MPSTOPO_STUDIES) run whole designs and sweeps: slow, and not built where
# no slow test runs (the portable and sanitizer presets).
if(MPSTOPO_STUDIES)
  add_test(NAME case2_cross_evaluation
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/case2_cross_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/case2_work)
  set_tests_properties(case2_cross_evaluation PROPERTIES SKIP_RETURN_CODE 77)
  # The same of the 3D pair, by CalculiX NLGEOM on 20-node bricks.
  add_test(NAME case2_3d_cross_evaluation
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/case2_cross_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/case2_3d_work scenes/3d)
  set_tests_properties(case2_3d_cross_evaluation PROPERTIES SKIP_RETURN_CODE 77)
  # The README's error figures cannot drift from what the engine computes.
  add_test(NAME readme_figures
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/readme_figures_test.sh $<TARGET_FILE:accuracy_sweep> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/readme_figures_work)
  set_tests_properties(case2_cross_evaluation case2_3d_cross_evaluation readme_figures PROPERTIES LABELS slow)
  # Their seconds on this machine kind (two cores): ctest starts the longest first on a fresh
  # build, which has no timings of an earlier run, so that they do not end the run alone.
  set_tests_properties(case2_3d_cross_evaluation PROPERTIES COST 210)
  set_tests_properties(case2_cross_evaluation PROPERTIES COST 75)
endif()
set_tests_properties(scenes PROPERTIES COST 150)
set_tests_properties(full_device PROPERTIES COST 110)
set_tests_properties(full_device PROPERTIES SKIP_RETURN_CODE 77)
if(TARGET embed_cantilever)
  add_test(NAME examples
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/examples_test.sh $<TARGET_FILE:embed_cantilever>
                   $<TARGET_FILE:optimize_stages> $<TARGET_FILE:mpstopo> ${PROJECT_SOURCE_DIR}/scenes
                   ${CMAKE_CURRENT_BINARY_DIR}/examples_work)
endif()
# A portable build runs the widest instruction set this processor has; the same unit tests (but the
# slow ones) again with the narrower ones forced (MPSTOPO_SIMD), so that every dispatched kernel
# table drives whole solves and designs, not only the kernel comparisons.
if(TARGET mpstopo_engine AND NOT MPSTOPO_NATIVE AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  foreach(isa fma3+avx2 sse2)
    add_test(NAME "unit tests with the ${isa} kernels"
             COMMAND mpstopo_tests --test-suite-exclude=slow,optimised_only --no-intro)
    set_tests_properties("unit tests with the ${isa} kernels" PROPERTIES ENVIRONMENT MPSTOPO_SIMD=${isa})
  endforeach()
endif()
# Where MPSTOPO_ASSERT is on (the sanitizer preset, Debug builds), a wrong call stops at it.
if(MPSTOPO_CHECKS OR CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_executable(check_probe check_probe.cpp)
  target_include_directories(check_probe PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(check_probe PRIVATE mpstopo::engine mpstopo_options)
  # The check aborts (SIGABRT), which CTest counts as a crash: the shell runs it and reports.
  add_test(NAME "MPSTOPO_ASSERT stops forces of a body whose bonds were not built"
           COMMAND sh -c "out=$($0 2>&1); status=$?; echo \"$out\"; [ $status -ne 0 ] && echo \"$out\" | grep -q 'check failed: body.bonds.stride == body.size(): the bond table is of another particle count'"
                   $<TARGET_FILE:check_probe>)
endif()
