# The fuzz targets' bodies (harness.cpp) are in every build: the regular suite replays the kept inputs
# of tests/fuzz/corpus through them. The libFuzzer executables fuzz_<target> only in a clang build with
# PHONGSPLAT_FUZZ=ON (tools/fuzz.sh).
add_library(ps_fuzz_harness STATIC ${CMAKE_CURRENT_SOURCE_DIR}/harness.cpp)
target_include_directories(ps_fuzz_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(ps_fuzz_harness PRIVATE ${PHONGSPLAT_WARNINGS})
target_link_libraries(ps_fuzz_harness PUBLIC ps_app)

if(PHONGSPLAT_FUZZ)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/harness.cpp PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
  foreach(target ply xyz las mesh splat_ply camera store)
    add_executable(fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_main.cpp)
    target_compile_definitions(fuzz_${target} PRIVATE PHONGSPLAT_FUZZ_TARGET="${target}")
    target_link_libraries(fuzz_${target} PRIVATE ps_fuzz_harness)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
