find_package(doctest REQUIRED)
add_executable(mpstopo_tests
  test_main.cpp
  test_tangent.cpp
)
target_include_directories(mpstopo_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(mpstopo_tests PRIVATE mpstopo_engine mpstopo_options doctest::doctest)
add_test(NAME mpstopo_tests COMMAND mpstopo_tests)
