find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(uavform_sim_tests
  sim/airframe_test.cpp
  sim/arkode_integrator_test.cpp
  sim/atmosphere_test.cpp
  sim/assignment_test.cpp
  sim/autopilot_test.cpp
  sim/baseline_controllers_test.cpp
  sim/closed_loop_test.cpp
  sim/cvode_integrator_test.cpp
  sim/cvode_vector_ops_test.cpp
  sim/formation_test.cpp
  sim/run_output_test.cpp
  sim/scene_file_test.cpp
  sim/safety_filter_test.cpp
  sim/small_qp_test.cpp
  sim/sng_test.cpp
)
target_link_libraries(uavform_sim_tests PRIVATE uavform_sim uavform_run uavform_io GTest::gtest_main
                      nlohmann_json::nlohmann_json SUNDIALS::nvecserial_shared)
target_compile_definitions(uavform_sim_tests PRIVATE UAVFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(uavform_sim_tests PROPERTIES LABELS "sim" DISCOVERY_TIMEOUT 60)

# app/: the command line as a user runs it (the real binary), the exit
# statuses, and the layering rules of the source tree.
add_executable(uavform_app_tests
  app/cli_test.cpp
  app/run_folder_cli_test.cpp
  app/study_cli_test.cpp
  app/layering_test.cpp
  app/exit_status_test.cpp
  ${PROJECT_SOURCE_DIR}/app/exit_status.cpp
  app/slurm_cli_test.cpp
)
target_link_libraries(uavform_app_tests PRIVATE uavform_sim uavform_run uavform_io uavform_slurm GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(uavform_app_tests PRIVATE
  UAVFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  UAVFORM_EXE="$<TARGET_FILE:uavform>")
add_dependencies(uavform_app_tests uavform)
gtest_discover_tests(uavform_app_tests PROPERTIES LABELS "app" DISCOVERY_TIMEOUT 60)

add_executable(uavform_io_tests io/atomic_write_test.cpp io/data_files_test.cpp io/read_file_test.cpp io/subprocess_test.cpp)
target_link_libraries(uavform_io_tests PRIVATE uavform_io GTest::gtest_main)
target_compile_definitions(uavform_io_tests PRIVATE UAVFORM_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
gtest_discover_tests(uavform_io_tests PROPERTIES LABELS "io" DISCOVERY_TIMEOUT 60)

add_executable(uavform_slurm_script_tests slurm/batch_script_test.cpp)
target_link_libraries(uavform_slurm_script_tests PRIVATE uavform_slurm uavform_io GTest::gtest_main)
gtest_discover_tests(uavform_slurm_script_tests PROPERTIES LABELS "slurm" DISCOVERY_TIMEOUT 60)

# The real binary interrupted by signals and writing to full disks (mounts a
# small tmpfs as root; skipped with the reason elsewhere). Renders, so "gl".
add_executable(uavform_robustness_tests app/interrupt_test.cpp app/disk_full_test.cpp)
target_link_libraries(uavform_robustness_tests PRIVATE uavform_render uavform_io GTest::gtest_main)
target_compile_definitions(uavform_robustness_tests PRIVATE UAVFORM_EXE="$<TARGET_FILE:uavform>")
add_dependencies(uavform_robustness_tests uavform)
gtest_discover_tests(uavform_robustness_tests PROPERTIES LABELS "gl" DISCOVERY_TIMEOUT 60)

add_executable(uavform_run_tests run/line_reader_test.cpp run/run_data_test.cpp run/run_summary_test.cpp run/run_writer_test.cpp)
target_link_libraries(uavform_run_tests PRIVATE uavform_run GTest::gtest_main nlohmann_json::nlohmann_json)
gtest_discover_tests(uavform_run_tests PROPERTIES LABELS "run" DISCOVERY_TIMEOUT 60)

add_executable(uavform_stats_tests stats/statistics_test.cpp)
target_link_libraries(uavform_stats_tests PRIVATE uavform_stats GTest::gtest_main)
gtest_discover_tests(uavform_stats_tests PROPERTIES LABELS "stats" DISCOVERY_TIMEOUT 60)

add_executable(uavform_study_tests study/study_test.cpp study/shard_merge_test.cpp)
target_link_libraries(uavform_study_tests PRIVATE uavform_study uavform_run GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(uavform_study_tests PRIVATE UAVFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(uavform_study_tests PROPERTIES LABELS "study" DISCOVERY_TIMEOUT 60)

# Command-line tests that render (need an OpenGL context).
add_executable(uavform_cli_gl_tests app/cli_gl_test.cpp app/slurm_cli_gl_test.cpp)
target_link_libraries(uavform_cli_gl_tests PRIVATE GTest::gtest_main)
target_compile_definitions(uavform_cli_gl_tests PRIVATE UAVFORM_EXE="$<TARGET_FILE:uavform>" UAVFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(uavform_cli_gl_tests uavform)
gtest_discover_tests(uavform_cli_gl_tests PROPERTIES LABELS "gl" DISCOVERY_TIMEOUT 60)

add_subdirectory(render)

# image/: PNG files. zlib builds the hand-made PNG chunks of png_io_test.cpp.
find_package(ZLIB REQUIRED)
add_executable(uavform_image_tests image/png_io_test.cpp)
target_link_libraries(uavform_image_tests PRIVATE uavform_image GTest::gtest_main ZLIB::ZLIB)
gtest_discover_tests(uavform_image_tests PROPERTIES LABELS "image" DISCOVERY_TIMEOUT 60)

# verify/: image checking. libxml2 reads the JUnit and HTML reports back;
# headless Chromium opens the HTML report (snapshot_report_test.cpp).
find_package(LibXml2 REQUIRED)
add_executable(uavform_verify_tests verify/baseline_test.cpp verify/folder_compare_test.cpp verify/image_compare_test.cpp verify/junit_test.cpp verify/markup_test.cpp verify/no_gl_test.cpp
               verify/snapshot_manifest_test.cpp verify/snapshot_report_test.cpp)
target_link_libraries(uavform_verify_tests PRIVATE uavform_verify GTest::gtest_main LibXml2::LibXml2)
gtest_discover_tests(uavform_verify_tests PROPERTIES LABELS "verify" DISCOVERY_TIMEOUT 60)
add_subdirectory(fuzz)

add_executable(uavform_figures_tests figures/figure_plot_test.cpp figures/figures_test.cpp figures/report_test.cpp figures/study_figures_test.cpp)
target_link_libraries(uavform_figures_tests PRIVATE uavform_figures uavform_study uavform_sim uavform_render GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(uavform_figures_tests PRIVATE UAVFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(uavform_figures_tests PROPERTIES LABELS "figures" DISCOVERY_TIMEOUT 60)

# `uavform compare` on folders (GL-free, label render) and `uavform snapshot`
# (renders, label gl), run as a user would. libxml2 reads their reports back.
find_package(LibXml2 REQUIRED)
foreach(t compare snapshot)
  add_executable(uavform_${t}_cli_tests app/${t}_cli_test.cpp)
  target_link_libraries(uavform_${t}_cli_tests PRIVATE uavform_verify GTest::gtest_main LibXml2::LibXml2)
  target_compile_definitions(uavform_${t}_cli_tests PRIVATE
    UAVFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    UAVFORM_EXE="$<TARGET_FILE:uavform>")
  add_dependencies(uavform_${t}_cli_tests uavform)
endforeach()
gtest_discover_tests(uavform_compare_cli_tests PROPERTIES LABELS "render" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(uavform_snapshot_cli_tests PROPERTIES LABELS "gl" DISCOVERY_TIMEOUT 60)

# Tests on a real single-node Slurm cluster (label slurm): the fixture
# slurm_cluster starts it with scripts/slurm-cluster.sh in a folder of this
# build tree's own (so two build trees can test at once) and stops it after
# the tests, pass or fail. Where the machine cannot run it (not root, no
# packages) the script exits 77: the start is skipped, and so are the tests,
# saying why.
string(MD5 _uavform_build_hash "${PROJECT_BINARY_DIR}")
string(SUBSTRING "${_uavform_build_hash}" 0 10 _uavform_build_hash)
set(UAVFORM_SLURM_TEST_DIR "/tmp/uavform-slurm-${_uavform_build_hash}")
add_executable(uavform_slurm_tests slurm/slurm_cluster_test.cpp)
target_link_libraries(uavform_slurm_tests PRIVATE GTest::gtest_main)
target_compile_definitions(uavform_slurm_tests PRIVATE
  UAVFORM_EXE="$<TARGET_FILE:uavform>" UAVFORM_SLURM_DIR="${UAVFORM_SLURM_TEST_DIR}")
add_dependencies(uavform_slurm_tests uavform)
add_test(NAME slurm_cluster_start COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/slurm-cluster.sh start ${UAVFORM_SLURM_TEST_DIR})
set_tests_properties(slurm_cluster_start PROPERTIES FIXTURES_SETUP slurm_cluster SKIP_RETURN_CODE 77 LABELS slurm TIMEOUT 120)
add_test(NAME slurm_cluster_stop COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/slurm-cluster.sh stop ${UAVFORM_SLURM_TEST_DIR})
set_tests_properties(slurm_cluster_stop PROPERTIES FIXTURES_CLEANUP slurm_cluster LABELS slurm TIMEOUT 60)
gtest_discover_tests(uavform_slurm_tests PROPERTIES LABELS slurm FIXTURES_REQUIRED slurm_cluster TIMEOUT 300
                     DISCOVERY_TIMEOUT 60)

# --- install/: `cmake --install` and the bash completion (cmake/install.cmake) ---
add_test(NAME install_relocated COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(install_relocated PROPERTIES LABELS install TIMEOUT 300)
add_test(NAME install_bash_completion COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/completion_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(install_bash_completion PROPERTIES LABELS install TIMEOUT 120)
