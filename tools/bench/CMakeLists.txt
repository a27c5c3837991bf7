# Benchmarks (bench_*) and reports (report_*): executables that print one JSON line per measurement.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/report_*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${PHONGSPLAT_WARNINGS})
  target_link_libraries(${name} PRIVATE ps_app)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # shared fixtures (compact_fixture.h)
  target_compile_definitions(${name} PRIVATE PHONGSPLAT_DATA_DIR="${PHONGSPLAT_DATA_DIR}")
endforeach()

# tests/ is added before this directory: test_app_build checks report_levels on a damaged meta.json.
if(TARGET test_app_build AND TARGET report_levels)
  target_compile_definitions(test_app_build PRIVATE REPORT_LEVELS_BINARY="$<TARGET_FILE:report_levels>")
  add_dependencies(test_app_build report_levels)
endif()
