cmake_minimum_required(VERSION 3.20)
project(mograph LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Same seed, same result natively and in WASM: no fused multiply-add contraction anywhere,
# and no fast-math. (Transcendentals come from core/include/mograph/detmath.hpp for the same reason.)
add_compile_options(-ffp-contract=off)

option(MOGRAPH_SANITIZE "AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(MOGRAPH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
option(MOGRAPH_FUZZ "libFuzzer targets (needs clang)" OFF)

if(EMSCRIPTEN)
  option(MOGRAPH_WASM_SIMD "-msimd128" ON)
  if(MOGRAPH_WASM_SIMD)
    add_compile_options(-msimd128)
  endif()
  # emscripten searches only its sysroot for packages; Eigen and nlohmann-json are header-only,
  # so take the host's configs.
  find_package(Eigen3 3.3 REQUIRED NO_MODULE PATHS /usr/share/eigen3/cmake NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH)
  # nlohmann's own config would add -isystem /usr/include, which shadows emscripten's libc headers
  # ("bits/libc-header-start.h not found"): expose only the nlohmann/ folder, through a symlink.
  find_path(MOGRAPH_JSON_INCLUDE nlohmann/json.hpp PATHS /usr/include NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH REQUIRED)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/json-include)
  file(CREATE_LINK ${MOGRAPH_JSON_INCLUDE}/nlohmann ${CMAKE_BINARY_DIR}/json-include/nlohmann SYMBOLIC)
  add_library(nlohmann_json::nlohmann_json INTERFACE IMPORTED)
  target_include_directories(nlohmann_json::nlohmann_json SYSTEM INTERFACE ${CMAKE_BINARY_DIR}/json-include)
else()
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(nlohmann_json 3 REQUIRED)
endif()

# ---- core: the one library every front end calls -------------------------------------------
file(GLOB MOGRAPH_CORE_SOURCES CONFIGURE_DEPENDS core/src/*.cpp)
add_library(mograph_core STATIC ${MOGRAPH_CORE_SOURCES})
target_include_directories(mograph_core PUBLIC core/include)
target_include_directories(mograph_core SYSTEM PRIVATE /usr/include/stb)
target_link_libraries(mograph_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_options(mograph_core PRIVATE -Wall -Wextra)
target_compile_definitions(mograph_core PUBLIC EIGEN_MPL2_ONLY)
# The grid kernel (core/src/grid_kernel*.cpp): one file per vector width, each with its own target
# flags, picked at run time (MOGRAPH_SIMD forces one). No FMA anywhere, so all give the same bits.
# -fno-math-errno lets the residual's sqrt vectorise (correctly rounded either way).
set(MOGRAPH_KERNEL_FLAGS -fno-math-errno)
set_source_files_properties(core/src/grid_kernel_sse2.cpp core/src/grid_kernel_wasm.cpp
  PROPERTIES COMPILE_OPTIONS "${MOGRAPH_KERNEL_FLAGS}")
if(NOT EMSCRIPTEN AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set_source_files_properties(core/src/grid_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "${MOGRAPH_KERNEL_FLAGS};-mavx2")
  set_source_files_properties(core/src/grid_kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS "${MOGRAPH_KERNEL_FLAGS};-mavx512f")
  target_compile_definitions(mograph_core PRIVATE MOGRAPH_X86_KERNELS=1)
endif()

if(EMSCRIPTEN)
  add_subdirectory(wasm)
  return()
endif()

if(MOGRAPH_FUZZ)  # fuzz builds: only the instrumented core and the fuzz targets
  add_subdirectory(fuzz)
  return()
endif()

find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)

# ---- cli -------------------------------------------------------------------------------------
file(GLOB MOGRAPH_CLI_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
add_executable(mograph ${MOGRAPH_CLI_SOURCES})
target_link_libraries(mograph PRIVATE mograph_core CLI11::CLI11 Threads::Threads)

# ---- server ------------------------------------------------------------------------------------
if(EXISTS ${CMAKE_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()

# ---- tests: one GoogleTest program per tests/test_*.cpp -------------------------------------
enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)
get_filename_component(MOGRAPH_DEFAULT_DATA_DIR ${CMAKE_SOURCE_DIR}/../shared/mocap ABSOLUTE)
file(GLOB MOGRAPH_TEST_SOURCES CONFIGURE_DEPENDS tests/test_*.cpp)
foreach(src ${MOGRAPH_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mograph_core GTest::gtest_main Threads::Threads)
  target_compile_definitions(${name} PRIVATE
    MOGRAPH_DEFAULT_DATA_DIR="${MOGRAPH_DEFAULT_DATA_DIR}"
    MOGRAPH_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
    MOGRAPH_CLI="$<TARGET_FILE:mograph>")
  add_dependencies(${name} mograph)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# ---- fuzz regressions: every fuzz target replays its saved crashes and the malformed corpora --
file(GLOB MOGRAPH_FUZZ_TARGETS CONFIGURE_DEPENDS fuzz/fuzz_*.cpp)
foreach(src ${MOGRAPH_FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(replay_${name} ${src} fuzz/replay_main.cpp)
  target_link_libraries(replay_${name} PRIVATE mograph_core)
  add_test(NAME replay_${name} COMMAND replay_${name} ${CMAKE_SOURCE_DIR}/fuzz/regressions/${name}
           ${CMAKE_SOURCE_DIR}/tests/data/malformed ${CMAKE_SOURCE_DIR}/tests/data/fuzz-seeds)
endforeach()

# ---- benchmarks ------------------------------------------------------------------------------
file(GLOB MOGRAPH_BENCH_SOURCES CONFIGURE_DEPENDS bench/bench_*.cpp)
foreach(src ${MOGRAPH_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mograph_core Threads::Threads)
endforeach()
# bench_grid's baseline: Eigen's GEMM built for this very CPU, in its own file (its Eigen namespace
# is renamed there, so nothing built with these flags leaks into the rest of the program).
target_sources(bench_grid PRIVATE bench/native_peak.cpp)
set_source_files_properties(bench/native_peak.cpp PROPERTIES COMPILE_OPTIONS "-march=native")
# Fingerprints of the grid and transition search from raw files, for the WASM comparison (tests/js).
add_executable(grid_digest bench/grid_digest.cpp)
target_link_libraries(grid_digest PRIVATE mograph_core Threads::Threads)
