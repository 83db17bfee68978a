# The scene reader's fuzz target (clang's libFuzzer, with AddressSanitizer, LeakSanitizer and
# UndefinedBehaviorSanitizer; the `fuzz` preset), and a deterministic run of it as a test.
add_executable(fuzz_scene fuzz_scene.cpp)
target_include_directories(fuzz_scene PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_scene PRIVATE mpstopo::io mpstopo_options)
target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
add_test(NAME fuzz_scene
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh $<TARGET_FILE:fuzz_scene>
                 ${CMAKE_CURRENT_SOURCE_DIR}/corpus ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work)
