find_package(GTest REQUIRED)
add_subdirectory(fuzz)
include(GoogleTest)

# One executable per test file, tests/test_<module>_<topic>.cpp, linked to its module only
# (test_app_* drive the phongsplat binary and may use everything below it).
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The hostile-input tests (readers, store checks, options, extremes, the kept fuzz inputs): labelled
# hostile_input: tools/test-sanitized.sh --hostile-only runs just these in the sanitizer build (a quick check).
set(hostile_input_tests test_io_readers test_io_laz test_io_mesh test_io_json test_io_store test_io_store_reader test_io_atomic_file test_preprocess_vdb_grids test_preprocess_verify test_preprocess_chunking test_app_options test_app_extremes test_app_fuzz_regressions)
foreach(src ${test_sources})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX MATCH "^test_([a-z]+)_" _ ${name})
  set(module ${CMAKE_MATCH_1})
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${PHONGSPLAT_WARNINGS})
  if(module MATCHES "^(geom|splat|io|stream|render|preprocess)$")
    target_link_libraries(${name} PRIVATE ps_${module})
  else()
    target_link_libraries(${name} PRIVATE ps_app)
    add_dependencies(${name} phongsplat)
  endif()
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PHONGSPLAT_DATA_DIR="${PHONGSPLAT_DATA_DIR}"
    PHONGSPLAT_BINARY="$<TARGET_FILE:phongsplat>"
    PHONGSPLAT_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
    PHONGSPLAT_ARTIFACTS="${CMAKE_BINARY_DIR}/artifacts")
  if(name IN_LIST hostile_input_tests)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS hostile_input)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  endif()
endforeach()

# The kept fuzz inputs (seeds and every input that once crashed) replayed through the fuzz targets' bodies.
target_link_libraries(test_app_fuzz_regressions PRIVATE ps_fuzz_harness)
target_compile_definitions(test_app_fuzz_regressions PRIVATE PHONGSPLAT_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus")

# Writes .vdb files OpenVDB's way (a grid with active tiles) that phongsplat's own writer never makes.
target_link_libraries(test_preprocess_vdb_grids PRIVATE OpenVDB::openvdb)
