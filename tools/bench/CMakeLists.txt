# Benchmarks (bench_*) and reports (report_*): executables that print one JSON line per measurement.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/report_*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${PHONGSPLAT_WARNINGS})
  target_link_libraries(${name} PRIVATE ps_app)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # shared fixtures (compact_fixture.h)
endforeach()
