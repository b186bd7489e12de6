# mograph-server: cpp-httplib (Debian ships a .pc + .so, no CMake config), nlohmann-json, threads.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(mograph_server_lib STATIC
  access.cpp app.cpp child_process.cpp client_limits.cpp connections.cpp datasets.cpp jobs.cpp
  mpi_build.cpp pipeline.cpp quota.cpp request_frame.cpp static_files.cpp store.cpp)
target_include_directories(mograph_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mograph_server_lib PUBLIC mograph_core PkgConfig::HTTPLIB
                      nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(mograph_server_lib PRIVATE -Wall -Wextra)

add_executable(mograph-server main.cpp)
target_link_libraries(mograph-server PRIVATE mograph_server_lib CLI11::CLI11)

# Tests: tests/server/test_*.cpp talk real HTTP to a server started in-process, or spawn the
# mograph-server binary (mograph_add_test: the root CMakeLists.txt). The --mpi tests also run
# the mograph CLI, under mpirun when mograph has MPI.
file(GLOB MOGRAPH_SERVER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/server/test_*.cpp)
set(MOGRAPH_SERVER_TEST_MPI)
if(MOGRAPH_HAVE_MPI)
  set(MOGRAPH_SERVER_TEST_MPI MOGRAPH_TESTS_HAVE_MPI=1)
endif()
foreach(src ${MOGRAPH_SERVER_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  mograph_add_test(${name} SOURCES ${src} LIBRARIES mograph_server_lib
                   DEFINITIONS MOGRAPH_SERVER_BIN="$<TARGET_FILE:mograph-server>" MOGRAPH_CLI="$<TARGET_FILE:mograph>"
                               ${MOGRAPH_SERVER_TEST_MPI}
                   DEPENDS mograph-server mograph)
endforeach()
