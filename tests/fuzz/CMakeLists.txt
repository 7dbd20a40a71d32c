# Fuzz harnesses, one per input uavform reads (tests/fuzz/README.md).
# With UAVFORM_FUZZ (CMake preset `fuzz`: clang, ASan + UBSan, libFuzzer)
# each harness is a libFuzzer binary fuzz_<name>, run by scripts/fuzz.sh.
# Otherwise each is a replay binary fuzz_<name>_replay, and CTest runs it
# over the harness's regression inputs (regressions/<name>/) and seeds.

# uavform_fuzz_harness(NAME SOURCES s... LIBS l... [REPLAY extra inputs...])
function(uavform_fuzz_harness name)
  cmake_parse_arguments(H "" "" "SOURCES;LIBS;REPLAY" ${ARGN})
  if(UAVFORM_FUZZ)
    add_executable(fuzz_${name} ${H_SOURCES})
    target_link_libraries(fuzz_${name} PRIVATE ${H_LIBS})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzzers fuzz_${name})
  else()
    add_executable(fuzz_${name}_replay ${H_SOURCES} replay_main.cpp)
    target_link_libraries(fuzz_${name}_replay PRIVATE ${H_LIBS})
    add_test(NAME FuzzRegressions.${name}
             COMMAND fuzz_${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name} ${H_REPLAY})
    set_tests_properties(FuzzRegressions.${name} PROPERTIES LABELS "fuzz")
  endif()
endfunction()

if(UAVFORM_FUZZ)
  add_custom_target(fuzzers)
endif()

uavform_fuzz_harness(scene SOURCES fuzz_scene.cpp LIBS uavform_sim
                     REPLAY ${PROJECT_SOURCE_DIR}/scenes)
uavform_fuzz_harness(run_folder SOURCES fuzz_run_folder.cpp LIBS uavform_run uavform_figures nlohmann_json::nlohmann_json
                     REPLAY ${CMAKE_CURRENT_SOURCE_DIR}/seeds/run_folder)
uavform_fuzz_harness(png SOURCES fuzz_png.cpp LIBS uavform_verify
                     REPLAY ${CMAKE_CURRENT_SOURCE_DIR}/seeds/png ${PROJECT_SOURCE_DIR}/tests/render/golden)
uavform_fuzz_harness(study SOURCES fuzz_study.cpp LIBS uavform_study
                     REPLAY ${PROJECT_SOURCE_DIR}/studies ${CMAKE_CURRENT_SOURCE_DIR}/seeds/study)
