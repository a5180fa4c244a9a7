cmake_minimum_required(VERSION 3.25)
project(ambd VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(AMBD_WERROR "Treat warnings as errors" ON)
option(AMBD_BUILD_TESTS "Build unit, integration tests and benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)
# Boost.Beast / Asio (header-only): the web server (web/).
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL 3 REQUIRED)  # web/: TLS (Beast ssl_stream)
# sd_notify(3): READY/STATUS/WATCHDOG/STOPPING to systemd (daemon/systemd_notify.cpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# One warning set for every target of ours.
add_library(ambd_warnings INTERFACE)
target_compile_options(ambd_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                               -Wno-sign-conversion -Wnon-virtual-dtor)
# g++ 12's -Wrestrict gives false positives on std::string concatenation at -O3 (GCC bug
# 105329); the release preset builds at -O3 with -Werror, so it is off.
target_compile_options(ambd_warnings INTERFACE -Wno-restrict)
if(AMBD_WERROR)
  target_compile_options(ambd_warnings INTERFACE -Werror)
endif()

# One library per room (docs/architecture.md): a file's folder says where it runs and what it
# may touch, and the link graph below is the dependency rule. The RT rooms (control/dsp,
# control/plant, control/controllers, supervisor, daemon/rig, daemon/rt) link neither
# nlohmann-json nor the design code; tests/repo/include_rules.sh checks the includes too.
# Sources are globbed per folder so that adding a file never needs a CMake edit.
function(ambd_room target)
  cmake_parse_arguments(ROOM "" "" "DIRS;PUBLIC;PRIVATE" ${ARGN})
  set(sources)
  foreach(dir IN LISTS ROOM_DIRS)
    file(GLOB found CONFIGURE_DEPENDS ${dir}/*.cpp)
    list(APPEND sources ${found})
  endforeach()
  list(FILTER sources EXCLUDE REGEX ".*/main\\.cpp$")
  add_library(${target} STATIC ${sources})
  target_link_libraries(${target} PUBLIC ${ROOM_PUBLIC} PRIVATE ambd_warnings ${ROOM_PRIVATE})
endfunction()

# control/: the math. Pure C++ on Eigen; no I/O, no threads, no clock.
ambd_room(ambd_dsp DIRS control/dsp PUBLIC Eigen3::Eigen)
target_include_directories(ambd_dsp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Eigen's headers are third-party: keep their warnings out of ours.
target_include_directories(ambd_dsp SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
target_compile_definitions(ambd_dsp PUBLIC EIGEN_MPL2_ONLY)
ambd_room(ambd_plant DIRS control/plant PUBLIC ambd_dsp)
ambd_room(ambd_controllers DIRS control/controllers PUBLIC ambd_dsp ambd_plant)
ambd_room(ambd_design DIRS control/design PUBLIC ambd_controllers)

# supervisor/: the state machine. Pure logic on an injected clock.
ambd_room(ambd_supervisor DIRS supervisor PUBLIC ambd_dsp)

# daemon/rig and daemon/rt: what the RT thread runs around the controller.
ambd_room(ambd_rig DIRS daemon/rig PUBLIC ambd_plant)
include(cmake/rig_dbc.cmake)  # daemon/rig's protocol header, from config/rig.dbc
ambd_room(ambd_rt DIRS daemon/rt PUBLIC ambd_controllers ambd_supervisor ambd_rig Threads::Threads)

# daemon/config, daemon/records, daemon/sim: off the RT thread (JSON, files, the simulator).
ambd_room(ambd_config DIRS daemon/config
          PUBLIC ambd_rt ambd_design nlohmann_json::nlohmann_json)
ambd_room(ambd_records DIRS daemon/records PUBLIC ambd_config)
ambd_room(ambd_sim DIRS daemon/sim PUBLIC ambd_config ambd_records)

# The version stamp (`ambd --version`, every report's "ambd_version"): the git describe of the
# source tree, regenerated at every build (cmake/build_version.cmake).
find_package(Git QUIET)
set(AMBD_BUILD_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/build_version.cpp)
add_custom_target(ambd_build_version
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
                          -DOUT=${AMBD_BUILD_VERSION_CPP} -DFALLBACK=${PROJECT_VERSION}
                          -DGIT=${GIT_EXECUTABLE} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/build_version.cmake
                  BYPRODUCTS ${AMBD_BUILD_VERSION_CPP}
                  COMMENT "Version stamp: git describe of the source tree")
target_sources(ambd_sim PRIVATE ${AMBD_BUILD_VERSION_CPP})
add_dependencies(ambd_sim ambd_build_version)

# web/: the operator's HTTP API, on its own threads; reaches the RT loop only through the
# channels (its command inbox, the status board), never the loop object.
ambd_room(ambd_web DIRS web PUBLIC ambd_records Boost::headers Threads::Threads OpenSSL::SSL
          OpenSSL::Crypto)

# daemon/: the process (run, systemd); main.cpp is the executable.
ambd_room(ambd_daemon DIRS daemon PUBLIC ambd_sim ambd_web PRIVATE PkgConfig::LIBSYSTEMD)

add_executable(ambd daemon/main.cpp)
target_link_libraries(ambd PRIVATE ambd_daemon ambd_warnings CLI11::CLI11)

# daemon/rigsim/: amb-rig-sim, the rig firmware emulated on the far side of the rig protocol
# (docs/rig-protocol.md): its own process, the built-in plant behind the UDP tunnel.
ambd_room(ambd_rigsim DIRS daemon/rigsim PUBLIC ambd_config)
add_executable(amb-rig-sim daemon/rigsim/main.cpp)
target_link_libraries(amb-rig-sim PRIVATE ambd_rigsim ambd_warnings CLI11::CLI11)

# web/ui: the dashboard's assets (npm + esbuild), built with the binary.
include(cmake/web_ui.cmake)

include(packaging/package.cmake)

if(AMBD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
