cmake_minimum_required(VERSION 3.25)
project(mpstopo VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MPSTOPO_NATIVE "Optimise for the machine that builds (-march=native)" ON)
option(MPSTOPO_WERROR "Treat warnings as errors" OFF)
option(MPSTOPO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MPSTOPO_BENCH "Build the benchmarks (needs Google Benchmark)" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# xsimd's CMake package names an optional xtl target that Debian does not ship; the headers
# are all the kernels need.
find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)
find_package(TBB REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PNG REQUIRED)
# SuiteSparse (Debian 12 ships no CMake package for it): CHOLMOD's supernodal Cholesky and
# UMFPACK's LU for the static solves, 4-5x faster than Eigen's own on our stiffness.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
add_library(suitesparse INTERFACE)
target_include_directories(suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(suitesparse INTERFACE ${CHOLMOD_LIBRARY} ${UMFPACK_LIBRARY})

# Settings every target of the project shares.
add_library(mpstopo_options INTERFACE)
target_compile_options(mpstopo_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                 -Wnon-virtual-dtor
                                                 # GCC 12 misreads _mm512_undefined_* inside its
                                                 # own AVX-512 headers (GCC bug 105593).
                                                 -Wno-maybe-uninitialized)
if(MPSTOPO_WERROR)
  target_compile_options(mpstopo_options INTERFACE -Werror)
endif()
if(MPSTOPO_NATIVE)
  target_compile_options(mpstopo_options INTERFACE -march=native)
endif()
if(MPSTOPO_SANITIZE)
  target_compile_options(mpstopo_options INTERFACE -fsanitize=address,undefined
                                                   -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(mpstopo_options INTERFACE -fsanitize=address,undefined)
endif()

# Kernels: header-only, so that other codes can embed them.
add_library(mpstopo_kernels INTERFACE)
target_include_directories(mpstopo_kernels INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(mpstopo_kernels SYSTEM INTERFACE ${XSIMD_INCLUDE_DIR})

add_subdirectory(engine)
add_subdirectory(tools)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(MPSTOPO_BENCH)
  add_subdirectory(bench)
endif()
