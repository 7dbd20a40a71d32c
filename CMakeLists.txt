cmake_minimum_required(VERSION 3.25)
project(uavform VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(UAVFORM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(UAVFORM_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(UAVFORM_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; CMake preset fuzz)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12 reports a false -Wrestrict overlap inside std::string's operator+
# ("text" + std::string) at -O2 (GCC bug 105329); nothing in our code aliases.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

# The version: the project's, plus, when built from a git checkout, the
# number of commits and the commit (0.1.0+git412.g515c859; ".dirty" when the
# tree had uncommitted changes at configure time). The count makes versions
# of later commits sort later (dpkg --compare-versions), as upgrades must;
# git describe's hash alone would not. `uavform --version` prints it and the
# package carries it. A commit reconfigures (the dependency on git's HEAD
# log), so it stays current.
set(UAVFORM_VERSION ${PROJECT_VERSION})
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-list --count HEAD WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                  OUTPUT_VARIABLE UAVFORM_GIT_COUNT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE UAVFORM_GIT_RC)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --abbrev=7 --exclude=* --dirty=.dirty
                  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} OUTPUT_VARIABLE UAVFORM_GIT_HASH
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --absolute-git-dir
                  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} OUTPUT_VARIABLE UAVFORM_GIT_DIR
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(UAVFORM_GIT_RC EQUAL 0 AND UAVFORM_GIT_COUNT MATCHES "^[0-9]+$" AND UAVFORM_GIT_HASH MATCHES "^[0-9a-f]+(\\.dirty)?$")
    set(UAVFORM_VERSION "${PROJECT_VERSION}+git${UAVFORM_GIT_COUNT}.g${UAVFORM_GIT_HASH}")
    if(EXISTS ${UAVFORM_GIT_DIR}/logs/HEAD)
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${UAVFORM_GIT_DIR}/logs/HEAD)
    endif()
  endif()
endif()

# The built-in default scene is scenes/paper_hexagon.toml, compiled in.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/scenes/paper_hexagon.toml UAVFORM_PAPER_SCENE)
configure_file(cmake/builtin_scene.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_scene.cpp @ONLY)
configure_file(cmake/uavform_version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/uavform_version.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS scenes/paper_hexagon.toml)
# Every shipped scene, compiled in by name (studies name their base scene).
file(GLOB UAVFORM_SCENE_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenes/*.toml)
list(SORT UAVFORM_SCENE_FILES)
set(UAVFORM_BUILTIN_SCENE_ENTRIES "")
foreach(f ${UAVFORM_SCENE_FILES})
  get_filename_component(stem ${f} NAME_WE)
  file(READ ${f} text)
  string(APPEND UAVFORM_BUILTIN_SCENE_ENTRIES "    {\"${stem}\", R\"uavform_scene(${text})uavform_scene\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${f})
endforeach()
configure_file(cmake/builtin_scenes.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_scenes.cpp @ONLY)
# The shipped aircraft meshes, compiled in: a lone binary renders.
include(cmake/embed_bytes.cmake)
uavform_embed_bytes(UAVFORM_MESH_FULL_BYTES ${CMAKE_CURRENT_SOURCE_DIR}/assets/cessna172_0p35.glb)
uavform_embed_bytes(UAVFORM_MESH_COARSE_BYTES ${CMAKE_CURRENT_SOURCE_DIR}/assets/cessna172_0p35_lod1.glb)
configure_file(cmake/shipped_meshes.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/shipped_meshes.cpp @ONLY)

# --- io/: writing files atomically, shared by sim/, render/ and figures/ ---
add_library(uavform_io STATIC io/atomic_write.cpp io/bad_input.cpp io/data_files.cpp io/interrupt.cpp io/read_file.cpp io/subprocess.cpp)
target_include_directories(uavform_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# --- run/: the run folder (trajectory.csv, w.csv, summary.json): its schema,
# the streaming writer and the validating reader, below sim/, render/ and figures/ ---
add_library(uavform_run STATIC run/line_reader.cpp run/run_data.cpp run/run_summary.cpp run/run_writer.cpp)
target_include_directories(uavform_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uavform_run PUBLIC Eigen3::Eigen PRIVATE uavform_io nlohmann_json::nlohmann_json)

# --- stats/: the statistics studies are summed up with (Wilson, quantiles) ---
add_library(uavform_stats STATIC stats/statistics.cpp)
target_include_directories(uavform_stats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# --- sim/: dynamics, assignment, game, controller, closed loop, scene files ---
add_library(uavform_sim STATIC
  sim/airframe.cpp
  sim/arkode_integrator.cpp
  sim/atmosphere.cpp
  sim/assignment.cpp
  sim/autopilot.cpp
  sim/baseline_controllers.cpp
  sim/closed_loop.cpp
  sim/cvode_integrator.cpp
  sim/sundials_problem.cpp
  sim/cvode_vector_ops.cpp
  sim/formation.cpp
  sim/random_stream.cpp
  sim/run_output.cpp
  sim/safety_filter.cpp
  sim/scenario.cpp
  sim/small_qp.cpp
  sim/scene_file.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_scene.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_scenes.cpp
  sim/sng.cpp
  sim/task_plan.cpp
)
target_include_directories(uavform_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(uavform_sim
  PUBLIC Eigen3::Eigen
  PRIVATE uavform_run uavform_io tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixband_shared SUNDIALS::sunlinsolband_shared
          SUNDIALS::sunnonlinsolfixedpoint_shared)

# --- study/: sweeps and Monte Carlo over scenes, on a thread pool, in shards ---
# The results table (results.csv) on its own: figures/ reads it without the simulator.
add_library(uavform_study_table STATIC study/results_table.cpp study/rankings.cpp)
target_include_directories(uavform_study_table PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uavform_study_table PUBLIC uavform_io PRIVATE uavform_run)

add_library(uavform_study STATIC
  study/aggregates.cpp
  study/index_ordered_lines.cpp
  study/scene_edit.cpp
  study/study_runner.cpp
  study/study_spec.cpp
  study/variants.cpp
)
target_include_directories(uavform_study PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uavform_study
  PUBLIC uavform_sim uavform_run uavform_study_table uavform_stats
  PRIVATE uavform_io tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Threads::Threads)

# --- image/: RGB images in memory and PNG files (libpng); no GL ---
find_package(PNG REQUIRED)
add_library(uavform_image STATIC image/png_io.cpp)
target_include_directories(uavform_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uavform_image PUBLIC Eigen3::Eigen uavform_io PRIVATE PNG::PNG)

# --- verify/: image checking: comparison, folders, snapshot manifests and
# baselines, the HTML report and JUnit; no GL ---
add_library(uavform_verify STATIC
  verify/baseline.cpp
  verify/folder_compare.cpp
  verify/image_compare.cpp
  verify/junit.cpp
  verify/markup.cpp
  verify/snapshot_manifest.cpp
  verify/snapshot_report.cpp
)
target_include_directories(uavform_verify PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uavform_verify PUBLIC uavform_image PRIVATE uavform_io nlohmann_json::nlohmann_json Threads::Threads)

# --- render/: headless OpenGL renderer (reads run folders; no physics) ---
find_package(assimp REQUIRED)
find_package(Freetype REQUIRED)
find_package(PkgConfig REQUIRED)
# OSMesa and EGL are loaded at run time (render/shared_library.hpp): only
# their headers are needed to build, and the binary does not link them, so
# commands that draw nothing never map Mesa and LLVM.
pkg_check_modules(OSMESA REQUIRED osmesa)
pkg_check_modules(EGL REQUIRED egl)

add_library(uavform_render STATIC
  render/egl_context.cpp
  render/frame_renderer.cpp
  render/gl_api.cpp
  render/gl_context.cpp
  render/gl_objects.cpp
  render/label_layout.cpp
  render/mesh.cpp
  render/osmesa_context.cpp
  render/overlay_layout.cpp
  render/render_job.cpp
  render/shared_library.cpp
  render/text.cpp
  render/view_frames.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/shipped_meshes.cpp
)
target_include_directories(uavform_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(uavform_render SYSTEM PRIVATE ${OSMESA_INCLUDE_DIRS} ${EGL_INCLUDE_DIRS})
target_link_libraries(uavform_render
  PUBLIC Eigen3::Eigen uavform_run uavform_image
  PRIVATE uavform_io ${CMAKE_DL_LIBS} assimp::assimp Freetype::Freetype
          nlohmann_json::nlohmann_json Threads::Threads)

# The mesh generator; its output, assets/cessna172_0p35.glb, is committed.
add_executable(uavform_make_mesh assets/generator/make_cessna.cpp)
target_link_libraries(uavform_make_mesh PRIVATE Eigen3::Eigen assimp::assimp)

# --- figures/: the paper's plots and the run report, drawn with PLplot ---
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot-c++ plplot)
add_library(uavform_figures STATIC
  figures/figure_data.cpp
  figures/figure_plot.cpp
  figures/figures_job.cpp
  figures/report.cpp
  figures/study_figure_data.cpp
  figures/study_report.cpp
)
target_include_directories(uavform_figures PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uavform_figures PUBLIC uavform_run uavform_study_table uavform_stats uavform_image PRIVATE uavform_io PkgConfig::PLPLOT
                      nlohmann_json::nlohmann_json)

# --- slurm/: Slurm batch scripts and their submission with sbatch ---
add_library(uavform_slurm STATIC slurm/batch_script.cpp)
target_link_libraries(uavform_slurm PRIVATE uavform_io)
target_include_directories(uavform_slurm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# --- app/: the uavform executable ---
add_executable(uavform
  app/main.cpp
  app/compare_command.cpp
  app/exit_status.cpp
  app/figures_command.cpp
  app/progress.cpp
  app/render_command.cpp
  app/simulate_command.cpp
  app/slurm_jobs.cpp
  app/snapshot_command.cpp
  app/still_times.cpp
  app/study_command.cpp
)
target_link_libraries(uavform PRIVATE uavform_sim uavform_study uavform_render uavform_verify uavform_image uavform_figures uavform_slurm uavform_io
                      CLI11::CLI11)

include(cmake/install.cmake)

if(UAVFORM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UAVFORM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "UAVFORM_FUZZ needs clang (libFuzzer): use the preset, cmake --preset fuzz")
  endif()
  add_subdirectory(tests/fuzz)
endif()
if(UAVFORM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
