find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file, tests/test_<module>_<topic>.cpp, linked to its module only
# (test_app_* and test_integration_* drive the phongsplat binary).
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${test_sources})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX MATCH "^test_([a-z]+)_" _ ${name})
  set(module ${CMAKE_MATCH_1})
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${PHONGSPLAT_WARNINGS})
  if(module STREQUAL "geom" OR module STREQUAL "splat" OR module STREQUAL "render")
    target_link_libraries(${name} PRIVATE ps_${module})
  else()
    target_link_libraries(${name} PRIVATE ps_io)
    add_dependencies(${name} phongsplat)
  endif()
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PHONGSPLAT_DATA_DIR="${PHONGSPLAT_DATA_DIR}"
    PHONGSPLAT_BINARY="$<TARGET_FILE:phongsplat>"
    PHONGSPLAT_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endforeach()
