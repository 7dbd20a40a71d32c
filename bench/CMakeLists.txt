find_package(benchmark REQUIRED)
add_executable(uavform_sim_bench sim_bench.cpp)
target_link_libraries(uavform_sim_bench PRIVATE uavform_sim benchmark::benchmark)
target_compile_definitions(uavform_sim_bench PRIVATE UAVFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(uavform_render_bench render_bench.cpp)
target_link_libraries(uavform_render_bench PRIVATE uavform_sim uavform_render benchmark::benchmark)
target_compile_definitions(uavform_render_bench PRIVATE UAVFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(uavform_run_bench run_bench.cpp)
target_link_libraries(uavform_run_bench PRIVATE uavform_run benchmark::benchmark)

add_executable(uavform_study_bench study_bench.cpp)
target_link_libraries(uavform_study_bench PRIVATE uavform_study benchmark::benchmark nlohmann_json::nlohmann_json)
# The merge benchmark writes its shards with the tests' synthetic shard maker.
target_include_directories(uavform_study_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
