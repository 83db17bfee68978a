add_executable(mpstopo mpstopo/main.cpp)
target_link_libraries(mpstopo PRIVATE mpstopo_engine mpstopo_options)

add_executable(surface_correction_study surface_correction_study.cpp)
target_link_libraries(surface_correction_study PRIVATE mpstopo_engine mpstopo_options)

# The CalculiX reference (writes plane-element models of lattice cells and runs ccx).
add_library(mpstopo_calculix STATIC calculix/calculix_model.cpp)
target_include_directories(mpstopo_calculix PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mpstopo_calculix PRIVATE mpstopo_options)

add_executable(accuracy_sweep accuracy_sweep.cpp)
target_link_libraries(accuracy_sweep PRIVATE mpstopo_engine mpstopo_options)
