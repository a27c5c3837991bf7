cmake_minimum_required(VERSION 3.25)
project(phongsplat VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# No forced build type: a plain `cmake -B build` gets the RelWithDebInfo default below only when the user
# chose none, because the fitter's tests and benchmarks are unbearably slow unoptimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PHONGSPLAT_BUILD_TESTS "Build the test suite" ON)
option(PHONGSPLAT_BUILD_BENCH "Build the benchmarks in tools/bench" ON)

find_package(glm REQUIRED)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(glfw3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
# Debian's OpenVDB ships its Find module here (it needs libboost-iostreams-dev).
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

# MPI, optional: `phongsplat build --mpi` (Open MPI from Debian: libopenmpi-dev). Without it everything
# else builds the same, and --mpi says what is missing.
option(PHONGSPLAT_WITH_MPI "use an MPI library for build --mpi when one is found" ON)
if(PHONGSPLAT_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only (the C++ bindings are deprecated)
  find_package(MPI COMPONENTS CXX)
endif()

# A sanitizer build of everything (tools/test-sanitized.sh runs the suite in one: address,undefined,float-cast-overflow).
# Any finding stops the process (no recovery), so a test that triggers one fails.
set(PHONGSPLAT_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for the whole build (empty: none)")
if(PHONGSPLAT_SANITIZE)
  add_compile_options(-fsanitize=${PHONGSPLAT_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")  # third-party header code the checks misreport (see the file)
    add_compile_options(-fsanitize-ignorelist=${CMAKE_SOURCE_DIR}/tests/sanitizer/ignorelist.txt)
  endif()
  add_link_options(-fsanitize=${PHONGSPLAT_SANITIZE})
endif()

# libFuzzer targets (tests/fuzz, tools/fuzz.sh): a clang build whose parsing code is instrumented for
# coverage (the source files listed after the modules below).
option(PHONGSPLAT_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
if(PHONGSPLAT_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "PHONGSPLAT_FUZZ needs clang (CXX=clang++)")
endif()

set(PHONGSPLAT_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

# One static library per module; arrows only point down: geom <- splat <- io <- stream <- render <- app.
# (src/app is a library too, so that its tests link the code itself; main.cpp is the executable.)
function(phongsplat_module name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cpp)
  list(FILTER sources EXCLUDE REGEX "/src/app/(main|allocation)\\.cpp$")  # the executable's own (entry point, allocator)
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(${name} PRIVATE ${PHONGSPLAT_WARNINGS})
  target_compile_definitions(${name} PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
endfunction()

phongsplat_module(ps_geom src/geom)
target_include_directories(ps_geom PUBLIC ${NANOFLANN_INCLUDE_DIR})
target_link_libraries(ps_geom PUBLIC glm::glm TBB::tbb Threads::Threads)

phongsplat_module(ps_splat src/splat)
target_link_libraries(ps_splat PUBLIC ps_geom)

phongsplat_module(ps_io src/io)
# The LAZ decoder helper of this source tree (io/laz_process.h; PHONGSPLAT_LAZ_HELPER overrides at run time).
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/io/laz_process.cpp PROPERTIES
  COMPILE_DEFINITIONS PHONGSPLAT_LAZ_HELPER="${CMAKE_SOURCE_DIR}/tools/laz/laz-decode.js")
target_link_libraries(ps_io PUBLIC ps_splat nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB)

# The streaming runtime: selection, loaders, caches. No GL, so that it is testable alone.
phongsplat_module(ps_stream src/stream)
target_link_libraries(ps_stream PUBLIC ps_io)

# Shaders are embedded into the binary (cmake/embed_shaders.cmake); the render module owns them.
file(GLOB shader_files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.glsl ${CMAKE_SOURCE_DIR}/shaders/*.h)
set(embedded_shaders ${CMAKE_BINARY_DIR}/generated/shader_sources.cpp)
string(REPLACE ";" "|" shader_list "${shader_files}")
add_custom_command(OUTPUT ${embedded_shaders}
  COMMAND ${CMAKE_COMMAND} -DOUT=${embedded_shaders} "-DSOURCES=${shader_list}" -P ${CMAKE_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${shader_files} ${CMAKE_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding shaders" VERBATIM)
phongsplat_module(ps_render src/render)
target_sources(ps_render PRIVATE ${embedded_shaders})
target_include_directories(ps_render PUBLIC ${CMAKE_SOURCE_DIR}/shaders)
target_link_libraries(ps_render PUBLIC ps_stream PkgConfig::EPOXY PkgConfig::EGL glfw PRIVATE PkgConfig::STB)

# The out-of-core preprocessor: OpenVDB stays inside preprocess/vdb_grids.cpp.
phongsplat_module(ps_preprocess preprocess)
target_include_directories(ps_preprocess PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ps_preprocess PUBLIC ps_io PRIVATE OpenVDB::openvdb)
if(MPI_CXX_FOUND)  # mpi.h stays inside preprocess/build_ranks.cpp
  set_source_files_properties(${CMAKE_SOURCE_DIR}/preprocess/build_ranks.cpp PROPERTIES COMPILE_DEFINITIONS PHONGSPLAT_MPI)
  target_link_libraries(ps_preprocess PRIVATE MPI::MPI_CXX)
  message(STATUS "MPI found: build --mpi enabled")
else()
  message(STATUS "MPI not found: build --mpi disabled (install libopenmpi-dev for it)")
endif()

phongsplat_module(ps_app src/app)

target_link_libraries(ps_app PUBLIC ps_render ps_preprocess nlohmann_json::nlohmann_json CLI11::CLI11)
# `tradeoff` draws its plots with tools/plot_tradeoff.py (matplotlib); PHONGSPLAT_PLOT overrides the path.
target_compile_definitions(ps_app PRIVATE PHONGSPLAT_PLOT_SCRIPT="${CMAKE_SOURCE_DIR}/tools/plot_tradeoff.py")
add_executable(phongsplat ${CMAKE_SOURCE_DIR}/src/app/main.cpp ${CMAKE_SOURCE_DIR}/src/app/allocation.cpp)
target_compile_options(phongsplat PRIVATE ${PHONGSPLAT_WARNINGS})
target_link_libraries(phongsplat PRIVATE ps_app)

# Coverage for the fuzzer only where the fuzz targets parse (every reader, the store's checks, cameras):
# -fsanitize=fuzzer-no-link traces every comparison; with every file instrumented the sanitizer suite's
# tests (fitting, building, rendering) ran 1.7x as long, for coverage nothing fuzzes.
if(PHONGSPLAT_FUZZ)
  file(GLOB fuzzed_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/io/*.cpp ${CMAKE_SOURCE_DIR}/src/render/camera*.cpp)
  list(APPEND fuzzed_sources ${CMAKE_SOURCE_DIR}/preprocess/store_verify.cpp ${CMAKE_SOURCE_DIR}/preprocess/vdb_grids.cpp)
  set_source_files_properties(${fuzzed_sources} PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
endif()

set(PHONGSPLAT_DATA_DIR "${CMAKE_SOURCE_DIR}/data" CACHE PATH "Where tools/fetch-data.sh put the real datasets")

if(PHONGSPLAT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PHONGSPLAT_BUILD_BENCH)
  add_subdirectory(tools/bench)
endif()
add_subdirectory(tools/gen)
