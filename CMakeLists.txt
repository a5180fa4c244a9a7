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
# sd_notify(3): READY/STATUS/WATCHDOG/STOPPING to systemd (daemon/systemd_notify.cpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# One warning set for every target of ours.
add_library(ambd_warnings INTERFACE)
target_compile_options(ambd_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                               -Wno-sign-conversion -Wnon-virtual-dtor)
if(AMBD_WERROR)
  target_compile_options(ambd_warnings INTERFACE -Werror)
endif()

# Source files are globbed per directory so that adding a file never needs a CMake edit.
# control/: the math. Pure C++ on Eigen; no I/O, no threads, no clock.
file(GLOB AMBD_CONTROL_SOURCES CONFIGURE_DEPENDS control/*.cpp control/plant/*.cpp)
add_library(ambd_control STATIC ${AMBD_CONTROL_SOURCES})
target_include_directories(ambd_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Eigen's headers are third-party: keep their warnings out of ours.
target_include_directories(ambd_control SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
target_link_libraries(ambd_control PUBLIC Eigen3::Eigen PRIVATE ambd_warnings)
target_compile_definitions(ambd_control PUBLIC EIGEN_MPL2_ONLY)

# supervisor/: the state machine that decides what the controller may do. Pure logic on an
# injected clock; includes only control/ headers.
file(GLOB AMBD_SUPERVISOR_SOURCES CONFIGURE_DEPENDS supervisor/*.cpp)
add_library(ambd_supervisor STATIC ${AMBD_SUPERVISOR_SOURCES})
target_link_libraries(ambd_supervisor PUBLIC ambd_control PRIVATE ambd_warnings)

# daemon/: config, scenarios, the simulator, the CLI.
file(GLOB AMBD_DAEMON_SOURCES CONFIGURE_DEPENDS daemon/*.cpp)
list(FILTER AMBD_DAEMON_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(ambd_daemon STATIC ${AMBD_DAEMON_SOURCES})
target_link_libraries(ambd_daemon PUBLIC ambd_control ambd_supervisor nlohmann_json::nlohmann_json
                                  Threads::Threads
                                  PRIVATE ambd_warnings PkgConfig::LIBSYSTEMD)
target_compile_definitions(ambd_daemon PUBLIC
                           AMBD_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

add_executable(ambd daemon/main.cpp)
target_link_libraries(ambd PRIVATE ambd_daemon ambd_warnings CLI11::CLI11)

# `cmake --install build/release` (prefix /usr/local, which config/ambd.service assumes): the
# binary, the shipped configs the service starts with, the unit and its sysusers.d entry.
# Creating the user and enabling the unit are left to the operator (docs/daemon.md, "Install").
install(TARGETS ambd RUNTIME DESTINATION bin)
install(DIRECTORY config/ DESTINATION share/ambd/config FILES_MATCHING PATTERN "*.json")
install(FILES config/ambd.service DESTINATION lib/systemd/system)
install(FILES config/ambd-sysusers.conf DESTINATION lib/sysusers.d RENAME ambd.conf)
install(FILES docs/daemon.md DESTINATION share/doc/ambd)

if(AMBD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
