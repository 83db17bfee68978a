add_library(mpstopo_engine STATIC
  bitmap_font.cpp
  body.cpp
  canvas.cpp
  ca_eso_rule.cpp
  connectivity.cpp
  design_domain.cpp
  bond_table.cpp
  dynamic_solver.cpp
  energy.cpp
  force_evaluator.cpp
  frequencies.cpp
  krylov.cpp
  lattice_index.cpp
  lattice_stencil.cpp
  material.cpp
  newton_step.cpp
  optimization_run.cpp
  optimizer.cpp
  picture.cpp
  plot.cpp
  residual.cpp
  results_io.cpp
  scene_setup.cpp
  scene_toml.cpp
  simulation.cpp
  sparse_solver.cpp
  static_solver.cpp
  support_check.cpp
  surface_correction.cpp
  tangent.cpp
  time_integration.cpp
  topology_change.cpp
  two_level_preconditioner.cpp
)
target_include_directories(mpstopo_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mpstopo_engine
  PUBLIC mpstopo_kernels Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE mpstopo_options tomlplusplus::tomlplusplus PNG::PNG suitesparse)
