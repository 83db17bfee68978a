# The engine in two libraries, by layer (a lower layer never includes a higher one):
#   model/     particles, bonds, surface correction, force evaluation, tangent, energies
#   solve/     static and dynamic solvers, Krylov, preconditioners, frequencies
#   optimize/  the CA-ESO optimiser
#   io/        scene files (TOML, PNG domains), result files (CSV, VTU, JSON, SVG, DXF, STL),
#              figures (cairo), the runs of the mpstopo program
#   distributed/  the static solve on PETSc across MPI ranks (mpstopo::distributed; optional)
# mpstopo::engine is model + solve + optimize and links no TOML, JSON, PNG, zlib or cairo library;
# mpstopo::io is io/.

add_library(mpstopo_suitesparse INTERFACE)
target_include_directories(mpstopo_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(mpstopo_suitesparse INTERFACE ${CHOLMOD_LIBRARY} ${UMFPACK_LIBRARY})

add_library(mpstopo_engine STATIC
  model/body.cpp
  model/bond_table.cpp
  model/conditions.cpp
  model/cell_outline.cpp
  model/cell_surface.cpp
  model/smooth_surface.cpp
  model/connectivity.cpp
  model/distance_transform.cpp
  model/energy.cpp
  model/force_evaluator.cpp
  model/force_operator.cpp
  model/lattice_extent.cpp
  model/lattice_index.cpp
  model/lattice_stencil.cpp
  model/material.cpp
  model/probe.cpp
  model/region.cpp
  model/residual.cpp
  model/simd_dispatch.cpp
  model/support_check.cpp
  model/surface_correction.cpp
  model/tangent.cpp
  solve/blas_threads.cpp
  solve/dynamic_solver.cpp
  solve/frequencies.cpp
  solve/krylov.cpp
  solve/newton_step.cpp
  solve/sparse_solver.cpp
  solve/solver_keys.cpp
  solve/static_solver.cpp
  solve/time_integration.cpp
  solve/aggregation_hierarchy.cpp
  solve/multilevel_preconditioner.cpp
  optimize/ca_eso_rule.cpp
  optimize/design_domain.cpp
  optimize/design_symmetry.cpp
  optimize/optimize_keys.cpp
  optimize/optimizer.cpp
  optimize/stress_filter.cpp
  optimize/topology_change.cpp
)
add_library(mpstopo::engine ALIAS mpstopo_engine)
# The SIMD kernels: once for the building machine in a native build (or off x86-64), else once
# per instruction set with its own flags, and the widest the processor runs is picked at run time
# (model/simd_dispatch.h).
# GCC 12 reports the _mm512_undefined_* of its own AVX-512 headers as uninitialised in these
# files at -O1 (GCC bug 105593), hence -Wno-uninitialized on them alone.
if(MPSTOPO_NATIVE OR NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(mpstopo_engine PRIVATE model/simd_kernels_native.cpp)
  set_source_files_properties(model/simd_kernels_native.cpp PROPERTIES COMPILE_OPTIONS -Wno-uninitialized)
else()
  target_sources(mpstopo_engine PRIVATE model/simd_kernels_avx512bw.cpp model/simd_kernels_avx2.cpp
                                        model/simd_kernels_sse2.cpp)
  set_source_files_properties(model/simd_kernels_avx512bw.cpp
                              PROPERTIES COMPILE_OPTIONS "-march=x86-64-v4;-Wno-uninitialized")
  set_source_files_properties(model/simd_kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS -march=x86-64-v3)
  target_compile_definitions(mpstopo_engine PRIVATE MPSTOPO_PORTABLE_SIMD)
endif()
# The same false positive of GCC 12 in Eigen's 6 x 6 eigenvalue solver under -march=native at -O1
# (the sanitizer build): the supports' check of the cubic lattice.
set_source_files_properties(model/support_check.cpp PROPERTIES COMPILE_OPTIONS -Wno-uninitialized)
set_target_properties(mpstopo_engine PROPERTIES EXPORT_NAME engine OUTPUT_NAME mpstopo_engine)
target_link_libraries(mpstopo_engine
  PUBLIC mpstopo_kernels Eigen3::Eigen TBB::tbb
  PRIVATE $<BUILD_INTERFACE:mpstopo_options> mpstopo_suitesparse ${CMAKE_DL_LIBS})
# The engine's sources include its internal headers from the source tree; a consumer sees only the
# public include tree (../CMakeLists.txt).
target_include_directories(mpstopo_engine PRIVATE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)

if(MPSTOPO_TOOLS)
  add_library(mpstopo_io STATIC
    io/animation.cpp
    io/body_pictures.cpp
    io/checkpoint.cpp
    io/design_files.cpp
    io/design_panels.cpp
    io/domain_image.cpp
    io/figure.cpp
    io/finished_design.cpp
    io/optimization_run.cpp
    io/progress.cpp
    io/output_folder.cpp
    io/output_file.cpp
    io/picture.cpp
    io/plot.cpp
    io/results_io.cpp
    io/run_summary.cpp
    io/scene_keys.cpp
    io/scene_setup.cpp
    io/scene_toml.cpp
    io/simulation.cpp
    io/solid_view.cpp
    io/vtk_files.cpp
  )
  add_library(mpstopo::io ALIAS mpstopo_io)
  set_target_properties(mpstopo_io PROPERTIES EXPORT_NAME io)
  target_link_libraries(mpstopo_io
    PUBLIC mpstopo_engine nlohmann_json::nlohmann_json
    PRIVATE $<BUILD_INTERFACE:mpstopo_options> tomlplusplus::tomlplusplus PNG::PNG ZLIB::ZLIB PkgConfig::cairo)
  target_include_directories(mpstopo_io PRIVATE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
endif()

if(MPSTOPO_HAVE_PETSC)
  add_library(mpstopo_distributed STATIC
    distributed/distributed.cpp
    distributed/lattice_partition.cpp
    distributed/petsc_static_solver.cpp
    distributed/distributed_multilevel.cpp
  )
  add_library(mpstopo::distributed ALIAS mpstopo_distributed)
  set_target_properties(mpstopo_distributed PROPERTIES EXPORT_NAME distributed)
  target_link_libraries(mpstopo_distributed
    PUBLIC mpstopo_io
    PRIVATE $<BUILD_INTERFACE:mpstopo_options> PkgConfig::PETSc MPI::MPI_CXX)
  target_include_directories(mpstopo_distributed PRIVATE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  target_compile_definitions(mpstopo_distributed INTERFACE MPSTOPO_HAVE_PETSC)
endif()
