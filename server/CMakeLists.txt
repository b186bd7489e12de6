# mograph-server: cpp-httplib (Debian ships a .pc + .so, no CMake config), nlohmann-json, threads.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(mograph_server_lib STATIC
  app.cpp datasets.cpp jobs.cpp pipeline.cpp static_files.cpp store.cpp)
target_include_directories(mograph_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mograph_server_lib PUBLIC mograph_core PkgConfig::HTTPLIB
                      nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(mograph_server_lib PRIVATE -Wall -Wextra)

add_executable(mograph-server main.cpp)
target_link_libraries(mograph-server PRIVATE mograph_server_lib CLI11::CLI11)

# Tests: tests/server/test_*.cpp (the root CMakeLists only globs tests/test_*.cpp). They talk
# real HTTP to a server started in-process, or spawn the mograph-server binary.
# The root adds this folder before its own enable_testing(), so enable it here too.
enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)
get_filename_component(MOGRAPH_SERVER_DEFAULT_DATA_DIR ${CMAKE_SOURCE_DIR}/../shared/mocap ABSOLUTE)
file(GLOB MOGRAPH_SERVER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/server/test_*.cpp)
foreach(src ${MOGRAPH_SERVER_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mograph_server_lib GTest::gtest_main Threads::Threads)
  target_compile_definitions(${name} PRIVATE
    MOGRAPH_DEFAULT_DATA_DIR="${MOGRAPH_SERVER_DEFAULT_DATA_DIR}"
    MOGRAPH_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
    MOGRAPH_SERVER_BIN="$<TARGET_FILE:mograph-server>")
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  add_dependencies(${name} mograph-server)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
