# The examples of README "Embedding". Built inside the mpstopo tree (add_subdirectory from its
# CMakeLists.txt) and equally as an outside project against an installed mpstopo:
#   cmake -S examples -B build/examples -DCMAKE_PREFIX_PATH=/where/mpstopo/is/installed
cmake_minimum_required(VERSION 3.25)
project(mpstopo_examples LANGUAGES CXX)

if(NOT TARGET mpstopo::engine)
  find_package(mpstopo 0.9 REQUIRED)
endif()

add_executable(embed_cantilever embed_cantilever.cpp)
target_link_libraries(embed_cantilever PRIVATE mpstopo::engine)

add_executable(optimize_stages optimize_stages.cpp)
target_link_libraries(optimize_stages PRIVATE mpstopo::engine)

# Where mpstopo was built with PETSc and MPI (mpstopo::distributed, <mpstopo/mpstopo_distributed.h>).
if(TARGET mpstopo::distributed)
  add_executable(distributed_cantilever distributed_cantilever.cpp)
  target_link_libraries(distributed_cantilever PRIVATE mpstopo::distributed)
endif()
