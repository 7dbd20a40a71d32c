# GL-free renderer tests (label render) and tests that need an OpenGL context
# through OSMesa or EGL (label gl).
add_library(uavform_render_test_util STATIC render_test_util.cpp)
target_link_libraries(uavform_render_test_util PUBLIC uavform_render uavform_verify GTest::gtest)
target_compile_definitions(uavform_render_test_util PUBLIC
  UAVFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" UAVFORM_BINARY_DIR="${PROJECT_BINARY_DIR}")

add_executable(uavform_render_tests label_layout_test.cpp mesh_test.cpp overlay_colors_test.cpp overlay_layout_test.cpp pose_test.cpp)
target_link_libraries(uavform_render_tests PRIVATE uavform_render_test_util GTest::gtest_main)
gtest_discover_tests(uavform_render_tests PROPERTIES LABELS "render" DISCOVERY_TIMEOUT 60)

add_executable(uavform_gl_tests snapshot_test.cpp frame_renderer_test.cpp cruise_scenes_test.cpp shipped_scenes_axes_test.cpp render_job_test.cpp backend_test.cpp)
# uavform_sim for cruise_scenes_test and shipped_scenes_axes_test, which simulate their scenes first.
target_link_libraries(uavform_gl_tests PRIVATE uavform_render_test_util uavform_sim GTest::gtest_main)
# Some tests run the executable as a user would (backends, start-up, ffmpeg).
target_compile_definitions(uavform_gl_tests PRIVATE UAVFORM_EXE="$<TARGET_FILE:uavform>")
add_dependencies(uavform_gl_tests uavform)
gtest_discover_tests(uavform_gl_tests PROPERTIES LABELS "gl" DISCOVERY_TIMEOUT 60)
