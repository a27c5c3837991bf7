# gen_points: streams N procedural or mesh samples with normals into a binary PLY (large inputs for the
# out-of-core preprocessor's tests and benchmarks, in memory that does not grow with N).
add_executable(gen_points ${CMAKE_CURRENT_SOURCE_DIR}/gen_points.cpp)
target_compile_options(gen_points PRIVATE ${PHONGSPLAT_WARNINGS})
target_link_libraries(gen_points PRIVATE ps_app)  # app/cli.h: the options, as the commands parse them

# tests/ is added before this directory, so its targets exist here: tell test_app_gen where the binary is.
if(TARGET test_app_gen)
  target_compile_definitions(test_app_gen PRIVATE GEN_POINTS_BINARY="$<TARGET_FILE:gen_points>")
  add_dependencies(test_app_gen gen_points)
endif()
