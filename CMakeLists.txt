cmake_minimum_required(VERSION 3.25)
# The version lives here alone: the package, `mpstopo --version` and every summary.json take it
# from project(VERSION) through the generated <mpstopo/version.h>.
project(mpstopo VERSION 0.9.0 DESCRIPTION "Topology optimisation with a particle (MPS) method"
        LANGUAGES CXX)

# A parent project that add_subdirectory()s mpstopo keeps its own build type and flags: the
# defaults below are only for mpstopo built on its own.
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# Off by default: a portable build picks the widest SIMD kernel the processor has at run time
# (engine/model/simd_dispatch.h). The presets turn it on for this machine.
option(MPSTOPO_NATIVE "Optimise for the machine that builds (-march=native)" OFF)
option(MPSTOPO_WERROR "Treat warnings as errors" OFF)
option(MPSTOPO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MPSTOPO_CHECKS "MPSTOPO_ASSERT on (engine/model/checks.h); always on in the Debug build type" OFF)
option(MPSTOPO_FUZZ "Build the scene reader's libFuzzer target (clang; the fuzz preset)" OFF)
option(MPSTOPO_TOOLS "Build the mpstopo program, the file formats and the studies" ON)
# The studies (tools/: accuracy sweeps, the 80 x 50 benchmark, length-scale and Case 2 studies)
# and the slow tests that run them; the presets that run no slow test leave them out.
option(MPSTOPO_STUDIES "Build the study programs of tools/ (with MPSTOPO_TOOLS)" ON)
option(MPSTOPO_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(MPSTOPO_BENCH "Build the benchmarks (needs Google Benchmark)" ${PROJECT_IS_TOP_LEVEL})
option(MPSTOPO_EXAMPLES "Build the examples (examples/)" ${PROJECT_IS_TOP_LEVEL})
option(MPSTOPO_INSTALL "Install the library and its CMake package" ${PROJECT_IS_TOP_LEVEL})
# The distributed path (engine/distributed/: the static solve on PETSc across MPI ranks), built
# when PETSc (pkg-config PETSc) and MPI are found; without them, or OFF, everything else builds
# and tests as before.
option(MPSTOPO_PETSC "Build the distributed path on PETSc and MPI when they are found" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# xsimd's CMake package names an optional xtl target that Debian does not ship; the headers
# are all the kernels need.
find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)
find_package(TBB REQUIRED)
# SuiteSparse (Debian 12 ships no CMake package for it): CHOLMOD's supernodal Cholesky and
# UMFPACK's LU for the static solves, 4-5x faster than Eigen's own on our stiffness.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
if(MPSTOPO_TOOLS)
  find_package(tomlplusplus REQUIRED)
  find_package(nlohmann_json REQUIRED)
  find_package(PNG REQUIRED)
  find_package(ZLIB REQUIRED)  # the compressed binary arrays of the .vtu files
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(cairo REQUIRED IMPORTED_TARGET cairo)  # figures: PNG, SVG and PDF with real text
endif()
set(MPSTOPO_HAVE_PETSC OFF)
if(MPSTOPO_TOOLS AND MPSTOPO_PETSC)
  pkg_check_modules(PETSc IMPORTED_TARGET PETSc)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C interface from C++, not the deprecated C++ bindings
  find_package(MPI COMPONENTS CXX)
  if(PETSc_FOUND AND MPI_CXX_FOUND)
    set(MPSTOPO_HAVE_PETSC ON)
    find_program(MPSTOPO_MPIRUN NAMES mpirun mpiexec)
  else()
    message(STATUS "mpstopo: PETSc or MPI not found: the distributed path is not built")
  endif()
endif()

# Settings every target of the project shares, never passed on to a consumer.
add_library(mpstopo_options INTERFACE)
target_compile_options(mpstopo_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                 -Wnon-virtual-dtor
                                                 # GCC 12 misreads _mm512_undefined_* inside its
                                                 # own AVX-512 headers (GCC bug 105593).
                                                 $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
if(MPSTOPO_WERROR)
  target_compile_options(mpstopo_options INTERFACE -Werror)
endif()
if(MPSTOPO_NATIVE)
  target_compile_options(mpstopo_options INTERFACE -march=native)
endif()
if(MPSTOPO_CHECKS)
  target_compile_definitions(mpstopo_options INTERFACE MPSTOPO_CHECKS)
else()
  target_compile_definitions(mpstopo_options INTERFACE $<$<CONFIG:Debug>:MPSTOPO_CHECKS>)
endif()
if(MPSTOPO_SANITIZE)
  target_compile_options(mpstopo_options INTERFACE -fsanitize=address,undefined
                                                   -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(mpstopo_options INTERFACE -fsanitize=address,undefined)
endif()
if(MPSTOPO_FUZZ)
  # Coverage for libFuzzer in every library the target links, and the sanitizers that make a
  # defect visible; the target itself adds libFuzzer's main (tests/fuzz).
  target_compile_options(mpstopo_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                   -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(mpstopo_options INTERFACE -fsanitize=address,undefined)
endif()

# mpstopo::kernels: header-only, so that other codes can embed them.
add_library(mpstopo_kernels INTERFACE)
add_library(mpstopo::kernels ALIAS mpstopo_kernels)
set_target_properties(mpstopo_kernels PROPERTIES EXPORT_NAME kernels)
target_compile_features(mpstopo_kernels INTERFACE cxx_std_20)
# The include tree a consumer sees, the same in the build and in the install: <mpstopo/mpstopo.h>
# (the public face), <mpstopo/version.h>, and under include/mpstopo the kernels/ folder and the
# engine's public headers that it includes as "kernels/..." and "engine/...". In the build it is
# a tree of links, so that a parent project sees neither tests/, tools/ nor the engine's
# internals (the engine's own sources include those from the source tree).
# The engine's headers that the two faces include, and no other (tools/check_install.sh holds
# the lists to what the faces include): a consumer sees these, in the build tree and in the
# install; the engine's internals (the Newton step, the multilevel preconditioner, the
# factorisations) it does not.
set(engine_public_headers
  engine/model/body.h
  engine/model/bond_table.h
  engine/model/box.h
  engine/model/conditions.h
  engine/model/energy.h
  engine/model/errors.h
  engine/model/force_evaluator.h
  engine/model/lattice_index.h
  engine/model/lattice_stencil.h
  engine/model/material.h
  engine/model/particles.h
  engine/model/probe.h
  engine/model/region.h
  engine/model/settings_schema.h
  engine/model/simd_dispatch.h
  engine/optimize/ca_eso_rule.h
  engine/optimize/design_domain.h
  engine/optimize/optimize_settings.h
  engine/optimize/optimizer.h
  engine/solve/dynamic_solver.h
  engine/solve/frequencies.h
  engine/solve/static_solver.h)
set(io_public_headers
  engine/io/body_pictures.h
  engine/io/colour.h
  engine/io/design_files.h
  engine/io/optimization_run.h
  engine/io/picture.h
  engine/io/plot.h
  engine/io/progress.h
  engine/io/results_io.h
  engine/io/scene.h
  engine/io/scene_keys.h
  engine/io/scene_setup.h
  engine/io/simulation.h
  engine/io/solid_view.h
  engine/io/vtk_files.h
  engine/model/cell_outline.h
  engine/model/cell_surface.h
  engine/model/smooth_surface.h)
# The distributed path's face (<mpstopo/mpstopo_distributed.h>) adds these, where it is built.
set(distributed_public_headers)
if(MPSTOPO_HAVE_PETSC)
  set(distributed_public_headers engine/distributed/distributed.h engine/io/static_backend.h)
endif()
set(MPSTOPO_INCLUDE_ROOT ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${MPSTOPO_INCLUDE_ROOT}/mpstopo)
# engine/ is a folder of links to the public headers alone (a build tree of an earlier version
# may hold a link to the whole source folder there: only the link is removed).
set(public_engine_tree ${MPSTOPO_INCLUDE_ROOT}/mpstopo/engine)
if(IS_SYMLINK ${public_engine_tree})
  file(REMOVE ${public_engine_tree})
endif()
file(REMOVE_RECURSE ${public_engine_tree})
foreach(header ${engine_public_headers} ${io_public_headers} ${distributed_public_headers})
  get_filename_component(folder ${header} DIRECTORY)
  file(MAKE_DIRECTORY ${MPSTOPO_INCLUDE_ROOT}/mpstopo/${folder})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${header} ${MPSTOPO_INCLUDE_ROOT}/mpstopo/${header} SYMBOLIC)
endforeach()
set(faces kernels engine/mpstopo.h engine/mpstopo_io.h)
if(MPSTOPO_HAVE_PETSC)
  list(APPEND faces engine/mpstopo_distributed.h)
else()
  file(REMOVE ${MPSTOPO_INCLUDE_ROOT}/mpstopo/mpstopo_distributed.h)
endif()
foreach(entry ${faces})
  get_filename_component(name ${entry} NAME)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${entry} ${MPSTOPO_INCLUDE_ROOT}/mpstopo/${name} SYMBOLIC)
endforeach()
configure_file(engine/version.h.in ${MPSTOPO_INCLUDE_ROOT}/mpstopo/version.h @ONLY)
target_include_directories(mpstopo_kernels INTERFACE
  $<BUILD_INTERFACE:${MPSTOPO_INCLUDE_ROOT}> $<BUILD_INTERFACE:${MPSTOPO_INCLUDE_ROOT}/mpstopo>
  $<INSTALL_INTERFACE:include> $<INSTALL_INTERFACE:include/mpstopo>)
target_include_directories(mpstopo_kernels SYSTEM INTERFACE $<BUILD_INTERFACE:${XSIMD_INCLUDE_DIR}>)

add_subdirectory(engine)
if(MPSTOPO_TOOLS)
  add_subdirectory(tools)
endif()
if(MPSTOPO_EXAMPLES)
  add_subdirectory(examples)
endif()

if(PROJECT_IS_TOP_LEVEL)
  include(CTest)
endif()
if(MPSTOPO_TESTS AND BUILD_TESTING AND MPSTOPO_TOOLS)
  add_subdirectory(tests)
endif()
if(MPSTOPO_BENCH AND MPSTOPO_TOOLS)
  add_subdirectory(bench)
endif()
if(MPSTOPO_FUZZ AND MPSTOPO_TOOLS AND BUILD_TESTING)
  add_subdirectory(tests/fuzz)
endif()


if(MPSTOPO_INSTALL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  set(package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/mpstopo)
  install(DIRECTORY kernels DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mpstopo FILES_MATCHING PATTERN "*.h")
  function(mpstopo_install_headers)
    foreach(header ${ARGN})
      get_filename_component(folder ${header} DIRECTORY)
      install(FILES ${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mpstopo/${folder})
    endforeach()
  endfunction()
  mpstopo_install_headers(${engine_public_headers})
  install(FILES engine/mpstopo.h ${MPSTOPO_INCLUDE_ROOT}/mpstopo/version.h
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mpstopo)
  set(exported mpstopo_kernels mpstopo_engine mpstopo_suitesparse)
  if(MPSTOPO_TOOLS)
    mpstopo_install_headers(${io_public_headers})
    install(FILES engine/mpstopo_io.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mpstopo)
    list(APPEND exported mpstopo_io)
    install(TARGETS mpstopo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    if(MPSTOPO_HAVE_PETSC)
      mpstopo_install_headers(${distributed_public_headers})
      install(FILES engine/mpstopo_distributed.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mpstopo)
      list(APPEND exported mpstopo_distributed)
    endif()
  endif()
  install(TARGETS ${exported} EXPORT mpstopoTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT mpstopoTargets NAMESPACE mpstopo:: DESTINATION ${package_dir})
  set(MPSTOPO_WITH_IO ${MPSTOPO_TOOLS})
  if(MPSTOPO_TOOLS AND MPSTOPO_HAVE_PETSC)
    set(MPSTOPO_WITH_DISTRIBUTED ON)
  else()
    set(MPSTOPO_WITH_DISTRIBUTED OFF)
  endif()
  configure_package_config_file(engine/mpstopoConfig.cmake.in ${PROJECT_BINARY_DIR}/mpstopoConfig.cmake
                                INSTALL_DESTINATION ${package_dir})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/mpstopoConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/mpstopoConfig.cmake ${PROJECT_BINARY_DIR}/mpstopoConfigVersion.cmake
          DESTINATION ${package_dir})
  install(FILES LICENSE README.md CHANGELOG.md docs/MODEL.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
endif()
