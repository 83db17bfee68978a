# Tools include their own helpers as "tools/...".
include_directories(${PROJECT_SOURCE_DIR})

add_executable(mpstopo mpstopo/main.cpp)
target_link_libraries(mpstopo PRIVATE mpstopo::io mpstopo_options)
if(MPSTOPO_HAVE_PETSC)
  target_link_libraries(mpstopo PRIVATE mpstopo::distributed)
endif()

# The CalculiX reference (writes plane-element models of lattice cells and runs ccx).
add_library(mpstopo_calculix STATIC calculix/calculix_model.cpp)
target_include_directories(mpstopo_calculix PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mpstopo_calculix PRIVATE mpstopo_options)

# Reference optimiser (SIMP) for the benchmark comparison.
add_library(mpstopo_reference STATIC reference/simp.cpp)
target_include_directories(mpstopo_reference PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mpstopo_reference PUBLIC Eigen3::Eigen PRIVATE TBB::tbb mpstopo_suitesparse mpstopo_options)

# A design's measures (members, thickness, grey) for the tests and the length-scale study.
add_library(mpstopo_design_metrics STATIC design_metrics.cpp)
target_include_directories(mpstopo_design_metrics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mpstopo_design_metrics PUBLIC mpstopo::io PRIVATE mpstopo_options)

# The 3D cantilever of the SIMP comparison at any size (its test and tools/cantilever_3d_study).
add_library(mpstopo_cantilever_3d STATIC cantilever_3d_comparison.cpp)
target_include_directories(mpstopo_cantilever_3d PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mpstopo_cantilever_3d PUBLIC mpstopo::io PRIVATE mpstopo_calculix mpstopo_reference mpstopo_options)

if(NOT MPSTOPO_STUDIES)
  return()
endif()

add_executable(surface_correction_study surface_correction_study.cpp)
target_link_libraries(surface_correction_study PRIVATE mpstopo::io mpstopo_options)

add_executable(accuracy_sweep accuracy_sweep.cpp)
target_link_libraries(accuracy_sweep PRIVATE mpstopo::io mpstopo_options)

add_executable(benchmark_80x50 benchmark_80x50.cpp)
target_link_libraries(benchmark_80x50 PRIVATE mpstopo_reference mpstopo_calculix nlohmann_json::nlohmann_json mpstopo_options)

add_executable(evaluate_design evaluate_design.cpp)
target_link_libraries(evaluate_design PRIVATE mpstopo::io mpstopo_calculix mpstopo_options)

add_executable(scaling_plots scaling_plots.cpp)
target_link_libraries(scaling_plots PRIVATE mpstopo::io nlohmann_json::nlohmann_json mpstopo_options)

# Designs of one scene at several spacings, measured and evaluated by CalculiX beside SIMP.
add_executable(length_scale_study length_scale_study.cpp)
target_link_libraries(length_scale_study PRIVATE mpstopo_design_metrics mpstopo_calculix mpstopo_reference
                      nlohmann_json::nlohmann_json mpstopo_options)
# Time against compliance for the filter radii of several length_scale_study runs.
add_executable(filter_radius_plot filter_radius_plot.cpp)
target_link_libraries(filter_radius_plot PRIVATE mpstopo::io nlohmann_json::nlohmann_json mpstopo_options)
# The 3D cantilever against SIMP at a size of one's choice, timed.
add_executable(cantilever_3d_study cantilever_3d_study.cpp)
target_link_libraries(cantilever_3d_study PRIVATE mpstopo_cantilever_3d mpstopo_calculix nlohmann_json::nlohmann_json
                      mpstopo_options)
