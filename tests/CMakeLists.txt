find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(uavform_sim_tests
  sim/airframe_test.cpp
  sim/assignment_test.cpp
  sim/autopilot_test.cpp
  sim/closed_loop_test.cpp
  sim/cvode_integrator_test.cpp
  sim/cvode_vector_ops_test.cpp
  sim/formation_test.cpp
  sim/run_output_test.cpp
  sim/scene_file_test.cpp
  sim/sng_test.cpp
  app/cli_test.cpp
  app/run_folder_cli_test.cpp
  app/study_cli_test.cpp
  app/layering_test.cpp
  io/atomic_write_test.cpp
)
target_link_libraries(uavform_sim_tests PRIVATE uavform_sim uavform_run uavform_io GTest::gtest_main nlohmann_json::nlohmann_json
                      SUNDIALS::nvecserial_shared)
target_compile_definitions(uavform_sim_tests PRIVATE
  UAVFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  UAVFORM_EXE="$<TARGET_FILE:uavform>")
add_dependencies(uavform_sim_tests uavform)
gtest_discover_tests(uavform_sim_tests PROPERTIES LABELS "sim" DISCOVERY_TIMEOUT 60)

add_executable(uavform_run_tests run/run_data_test.cpp run/run_writer_test.cpp)
target_link_libraries(uavform_run_tests PRIVATE uavform_run GTest::gtest_main)
gtest_discover_tests(uavform_run_tests PROPERTIES LABELS "run" DISCOVERY_TIMEOUT 60)

add_executable(uavform_study_tests study/study_test.cpp)
target_link_libraries(uavform_study_tests PRIVATE uavform_study uavform_run GTest::gtest_main)
gtest_discover_tests(uavform_study_tests PROPERTIES LABELS "study" DISCOVERY_TIMEOUT 60)

# Command-line tests that render (need an OpenGL context).
add_executable(uavform_cli_gl_tests app/cli_gl_test.cpp)
target_link_libraries(uavform_cli_gl_tests PRIVATE GTest::gtest_main)
target_compile_definitions(uavform_cli_gl_tests PRIVATE UAVFORM_EXE="$<TARGET_FILE:uavform>")
add_dependencies(uavform_cli_gl_tests uavform)
gtest_discover_tests(uavform_cli_gl_tests PROPERTIES LABELS "gl" DISCOVERY_TIMEOUT 60)

add_subdirectory(render)

add_executable(uavform_figures_tests figures/figures_test.cpp figures/report_test.cpp)
target_link_libraries(uavform_figures_tests PRIVATE uavform_figures uavform_sim uavform_render GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(uavform_figures_tests PRIVATE UAVFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(uavform_figures_tests PROPERTIES LABELS "figures" DISCOVERY_TIMEOUT 60)

# `uavform compare` on folders (GL-free, label render) and `uavform snapshot`
# (renders, label gl), run as a user would. libxml2 reads their reports back.
find_package(LibXml2 REQUIRED)
foreach(t compare snapshot)
  add_executable(uavform_${t}_cli_tests app/${t}_cli_test.cpp)
  target_link_libraries(uavform_${t}_cli_tests PRIVATE uavform_render GTest::gtest_main LibXml2::LibXml2)
  target_compile_definitions(uavform_${t}_cli_tests PRIVATE
    UAVFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    UAVFORM_EXE="$<TARGET_FILE:uavform>")
  add_dependencies(uavform_${t}_cli_tests uavform)
endforeach()
gtest_discover_tests(uavform_compare_cli_tests PROPERTIES LABELS "render" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(uavform_snapshot_cli_tests PROPERTIES LABELS "gl" DISCOVERY_TIMEOUT 60)
