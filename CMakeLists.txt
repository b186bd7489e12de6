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
  # fast_float (header-only, the loaders' number parser): the same, only its fast_float/ folder.
  find_path(MOGRAPH_FAST_FLOAT_INCLUDE fast_float/fast_float.h PATHS /usr/include NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH REQUIRED)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/fast-float-include)
  file(CREATE_LINK ${MOGRAPH_FAST_FLOAT_INCLUDE}/fast_float ${CMAKE_BINARY_DIR}/fast-float-include/fast_float SYMBOLIC)
  add_library(FastFloat::fast_float INTERFACE IMPORTED)
  target_include_directories(FastFloat::fast_float SYSTEM INTERFACE ${CMAKE_BINARY_DIR}/fast-float-include)
else()
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(FastFloat REQUIRED)
endif()

# ---- core: the one library every front end calls -------------------------------------------
file(GLOB MOGRAPH_CORE_SOURCES CONFIGURE_DEPENDS core/src/*.cpp)

# Optional readers and writers (DESIGN 4b): used when found, and the configure output says so.
# glTF/GLB: tinygltf, header-only (core/src/gltf_*.cpp), also in the WASM build. Only the header
# is used, through a folder of its own: emscripten must not see the rest of /usr/include.
option(MOGRAPH_GLTF "glTF/GLB import and export when tinygltf (libtinygltf-dev) is found" ON)
if(MOGRAPH_GLTF)
  find_path(MOGRAPH_TINYGLTF_DIR tiny_gltf.h PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH)
endif()
if(MOGRAPH_GLTF AND MOGRAPH_TINYGLTF_DIR)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/tinygltf-include)
  file(CREATE_LINK ${MOGRAPH_TINYGLTF_DIR}/tiny_gltf.h ${CMAKE_BINARY_DIR}/tinygltf-include/tiny_gltf.h SYMBOLIC)
  set(MOGRAPH_HAVE_GLTF ON)
  message(STATUS "mograph: glTF/GLB import and export: yes (tinygltf)")
else()
  list(FILTER MOGRAPH_CORE_SOURCES EXCLUDE REGEX "/gltf_[^/]*\\.cpp$")
  message(STATUS "mograph: glTF/GLB import and export: no (install libtinygltf-dev)")
endif()
# FBX: assimp (core/src/fbx_*.cpp), native builds only.
option(MOGRAPH_FBX "FBX import when assimp (libassimp-dev) is found" ON)
if(MOGRAPH_FBX AND NOT EMSCRIPTEN)
  find_package(assimp 5 CONFIG QUIET)
endif()
if(MOGRAPH_FBX AND assimp_FOUND AND NOT EMSCRIPTEN)
  set(MOGRAPH_HAVE_FBX ON)
  message(STATUS "mograph: FBX import: yes (assimp ${assimp_VERSION})")
else()
  list(FILTER MOGRAPH_CORE_SOURCES EXCLUDE REGEX "/fbx_[^/]*\\.cpp$")
  if(EMSCRIPTEN)
    message(STATUS "mograph: FBX import: no (not in WASM; the page reads FBX with three.js's FBXLoader)")
  else()
    message(STATUS "mograph: FBX import: no (install libassimp-dev)")
  endif()
endif()

add_library(mograph_core STATIC ${MOGRAPH_CORE_SOURCES})
target_include_directories(mograph_core PUBLIC core/include)
target_include_directories(mograph_core SYSTEM PRIVATE /usr/include/stb)
target_link_libraries(mograph_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE FastFloat::fast_float)
target_compile_options(mograph_core PRIVATE -Wall -Wextra)
# Eigen's SSE/AVX paths (quaternion products, small fixed-size algebra) round differently from
# the scalar code the WASM build runs (Eigen 3.4 has no WASM SIMD path), so every target runs
# Eigen scalar: same bits everywhere. The grid, the hot loop, has its own SIMD kernel.
target_compile_definitions(mograph_core PUBLIC EIGEN_MPL2_ONLY EIGEN_DONT_VECTORIZE)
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
if(MOGRAPH_HAVE_GLTF)
  target_include_directories(mograph_core SYSTEM PRIVATE ${CMAKE_BINARY_DIR}/tinygltf-include)
  target_compile_definitions(mograph_core PUBLIC MOGRAPH_HAVE_GLTF)
endif()
if(MOGRAPH_HAVE_FBX)
  # Not linked: core/src/fbx_read.cpp loads assimp on the first FBX (it would add about 5 ms of
  # dynamic linking to every run of the CLI). Its headers, and the library's name to load.
  target_include_directories(mograph_core SYSTEM PRIVATE $<TARGET_PROPERTY:assimp::assimp,INTERFACE_INCLUDE_DIRECTORIES>)
  target_compile_definitions(mograph_core PRIVATE "MOGRAPH_ASSIMP_SONAME=\"$<TARGET_SONAME_FILE_NAME:assimp::assimp>\"")
  target_link_libraries(mograph_core PRIVATE ${CMAKE_DL_LIBS})
  target_compile_definitions(mograph_core PUBLIC MOGRAPH_HAVE_FBX)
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
# Sharded graph builds (`mpirun -np N mograph graph build`) when an MPI is found (Debian:
# openmpi-bin libopenmpi-dev). Not under the sanitizers: Open MPI's own allocations at exit read
# as leaks there, and the sharded path is the same core code the thread-sharded tests run.
option(MOGRAPH_MPI "mpirun -np N mograph graph build: the grid's tiles over N ranks, when MPI is found" ON)
if(MOGRAPH_MPI AND NOT MOGRAPH_SANITIZE)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(MPI_CXX_FOUND)
  target_link_libraries(mograph PRIVATE MPI::MPI_CXX)
  target_compile_definitions(mograph PRIVATE MOGRAPH_HAVE_MPI)
  set(MOGRAPH_HAVE_MPI ON)
  message(STATUS "mograph: MPI sharded builds on (${MPI_CXX_LIBRARY_VERSION_STRING})")
endif()

# ---- tests: mograph_add_test() makes one GoogleTest program (used here and in server/) -------
enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)
get_filename_component(MOGRAPH_DEFAULT_DATA_DIR ${CMAKE_SOURCE_DIR}/../shared/mocap ABSOLUTE)

# mograph_add_test(<name> SOURCES <file>... LIBRARIES <target>...
#                  [DEFINITIONS <NAME=value>...] [DEPENDS <target>...])
# Every test program links GoogleTest's main and threads, has tests/ on its include path, and
# knows MOGRAPH_DEFAULT_DATA_DIR (the real CMU data, ../shared/mocap) and MOGRAPH_TEST_DATA
# (tests/data). DEPENDS: programs the tests run (built first).
function(mograph_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "" "" "SOURCES;LIBRARIES;DEFINITIONS;DEPENDS")
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBRARIES} GTest::gtest_main Threads::Threads)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    MOGRAPH_DEFAULT_DATA_DIR="${MOGRAPH_DEFAULT_DATA_DIR}"
    MOGRAPH_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
    ${T_DEFINITIONS})
  if(T_DEPENDS)
    add_dependencies(${name} ${T_DEPENDS})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# ---- server ------------------------------------------------------------------------------------
add_subdirectory(server)

# ---- tests of the core (tests/test_*.cpp) and of the command line (tests/cli/test_*.cpp) -----
file(GLOB MOGRAPH_TEST_SOURCES CONFIGURE_DEPENDS tests/test_*.cpp)
foreach(src ${MOGRAPH_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  mograph_add_test(${name} SOURCES ${src} LIBRARIES mograph_core)
endforeach()
# Only these run the mograph binary.
file(GLOB MOGRAPH_CLI_TEST_SOURCES CONFIGURE_DEPENDS tests/cli/test_*.cpp)
foreach(src ${MOGRAPH_CLI_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "_mpi$" AND NOT MOGRAPH_HAVE_MPI)
    continue()  # test_cli_mpi, test_cli_build_job_mpi: need mpirun and an MPI build
  endif()
  mograph_add_test(${name} SOURCES ${src} LIBRARIES mograph_core
                   DEFINITIONS MOGRAPH_CLI="$<TARGET_FILE:mograph>" DEPENDS mograph)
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
