find_package(GTest REQUIRED)
include(GoogleTest)

# The source tree's path for the tests that read shipped configs and docs (tests/repo_path.hpp);
# a definition of the test targets only, never of the daemon's.
add_library(ambd_test_source_tree INTERFACE)
target_compile_definitions(ambd_test_source_tree INTERFACE AMBD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Unit tests: one executable for the whole directory, each test registered with CTest.
file(GLOB AMBD_UNIT_TESTS CONFIGURE_DEPENDS unit/*.cpp)
add_executable(ambd_unit_tests ${AMBD_UNIT_TESTS})
target_link_libraries(ambd_unit_tests PRIVATE ambd_daemon ambd_warnings ambd_test_source_tree
                                              GTest::gtest_main)
gtest_discover_tests(ambd_unit_tests DISCOVERY_TIMEOUT 60)

add_subdirectory(can)  # the rig protocol through standard tools (tests/can)
add_subdirectory(can_vm)  # the SocketCAN link on a real kernel CAN stack, under qemu (tests/can_vm)

# Integration tests: drive the real `ambd` binary and the simulator end to end.
file(GLOB AMBD_INTEGRATION_TESTS CONFIGURE_DEPENDS integration/*.cpp)
if(AMBD_INTEGRATION_TESTS)
  add_executable(ambd_integration_tests ${AMBD_INTEGRATION_TESTS})
  target_link_libraries(ambd_integration_tests PRIVATE ambd_daemon ambd_warnings
                                                       ambd_test_source_tree GTest::gtest_main)
  target_compile_definitions(ambd_integration_tests PRIVATE AMBD_BINARY="$<TARGET_FILE:ambd>")
  add_dependencies(ambd_integration_tests ambd)
  gtest_discover_tests(ambd_integration_tests DISCOVERY_TIMEOUT 60)
endif()

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()

# config/ambd.service: systemd-analyze verify (against the built binary) and security exposure.
add_test(NAME systemd_unit
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/systemd/check_unit.sh $<TARGET_FILE:ambd>
                 ${PROJECT_SOURCE_DIR}/config)

# config/ambd.service under a real systemd: a Debian 12 VM (qemu) boots with systemd as PID 1,
# the build is installed there and service_checks.sh checks the running service. The image is
# built once into AMBD_SYSTEMD_VM_DIR (1.5-6 min, ~120 MB from the Debian mirror) and reused.
set(AMBD_SYSTEMD_VM_DIR "${CMAKE_BINARY_DIR}/systemd-vm" CACHE PATH
    "Where the ctest systemd_vm keeps its Debian 12 VM image (built on first use)")
set(AMBD_SYSTEMD_VM_TEST ${CMAKE_CURRENT_SOURCE_DIR}/systemd/vm/systemd_vm_test.sh)
# The image build is mostly downloads and dpkg: started first (COST), beside the other tests.
add_test(NAME systemd_vm_image COMMAND bash ${AMBD_SYSTEMD_VM_TEST} image ${AMBD_SYSTEMD_VM_DIR})
set_tests_properties(systemd_vm_image PROPERTIES LABELS systemd-vm FIXTURES_SETUP systemd_vm_image
                                                 TIMEOUT 1200 COST 10000 SKIP_RETURN_CODE 77)
# The VM's two emulated CPUs take both cores: it runs alone (RUN_SERIAL), so that neither it nor
# the other tests run on a machine loaded by the other.
add_test(NAME systemd_vm COMMAND bash ${AMBD_SYSTEMD_VM_TEST} run ${CMAKE_BINARY_DIR}
                                 ${AMBD_SYSTEMD_VM_DIR})
set_tests_properties(systemd_vm PROPERTIES LABELS systemd-vm FIXTURES_REQUIRED systemd_vm_image
                                           TIMEOUT 900 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

add_test(NAME no_merge_markers
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/no_merge_markers.sh ${PROJECT_SOURCE_DIR})

# The layout's dependency rule on every #include (docs/architecture.md).
add_test(NAME include_rules
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/include_rules.sh ${PROJECT_SOURCE_DIR})

# Docs that cannot go stale (label docs): the result tables and the README's result rows are
# regenerated from this build's reports and compared with the committed files, and the demo
# is run and its log compared with the README's by shape (tools/*.py --check); the version
# stamp is the build's git describe. The ci binary gives the release
# binary's figures digit for digit (no -ffast-math: -O2 and -O3 do the same IEEE arithmetic).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(generator paper_a_table paper_b_table readme_results readme_demo_log fault_battery)
  add_test(NAME docs_${generator}
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/${generator}.py --check
                   --ambd $<TARGET_FILE:ambd>)
  set_tests_properties(docs_${generator} PROPERTIES LABELS docs TIMEOUT 600)
endforeach()
add_test(NAME docs_version_stamp
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/version_stamp_test.py
                 $<TARGET_FILE:ambd> ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION})
set_tests_properties(docs_version_stamp PROPERTIES LABELS docs)

# The Debian package (packaging/package.cmake): cpack, dpkg-deb, lintian, and the installed
# binary on the installed configs from another working directory (tests/package/check_deb.sh).
add_test(NAME package
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/check_deb.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION})
set_tests_properties(package PROPERTIES LABELS package TIMEOUT 300)

# GET /metrics through Debian's Prometheus parser (python3-prometheus-client, so Debian's own
# python3, not another one on PATH): the daemon on the sim rig, scraped while levitated.
add_test(NAME web_metrics_format
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/web/metrics_format_test.py
                 $<TARGET_FILE:ambd> ${PROJECT_SOURCE_DIR}/config/ambd.json)
set_tests_properties(web_metrics_format PROPERTIES LABELS web TIMEOUT 120)

# Fuzz targets (label fuzz, tests/fuzz): libFuzzer needs clang, the main build is g++, so the
# test builds tests/fuzz as a project of its own with clang++-14 against this build's static
# libraries (listed here in link order), then runs each target for a fixed time.
set(AMBD_FUZZ_SECONDS 6 CACHE STRING "Seconds each fuzz target runs in the ctest fuzz")
find_program(AMBD_CLANGXX NAMES clang++-14 clang++)
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/fuzz/ambd_libs.cmake
     CONTENT "set(AMBD_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\")
set(AMBD_LIBS $<TARGET_FILE:ambd_web> $<TARGET_FILE:ambd_records> $<TARGET_FILE:ambd_config> \
$<TARGET_FILE:ambd_design> $<TARGET_FILE:ambd_rt> $<TARGET_FILE:ambd_rig> \
$<TARGET_FILE:ambd_controllers> $<TARGET_FILE:ambd_supervisor> $<TARGET_FILE:ambd_plant> \
$<TARGET_FILE:ambd_dsp>)
")
add_test(NAME fuzz COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh ${PROJECT_SOURCE_DIR}
                           ${CMAKE_BINARY_DIR}/fuzz ${AMBD_CLANGXX} ${AMBD_FUZZ_SECONDS})
# Its clang build and the fuzzers take both cores: nothing else runs beside it (PROCESSORS).
set_tests_properties(fuzz PROPERTIES LABELS fuzz TIMEOUT 900 PROCESSORS 2)

# The dashboard in a browser (tests/e2e/dashboard_test.mjs): Playwright (playwright-core from
# web/ui's lock) drives Debian's chromium headless against `ambd run` on the sim rig; its
# screenshot is build/<preset>/tests/e2e/dashboard.png.
find_program(AMBD_CHROMIUM chromium)
add_test(NAME e2e_dashboard
         COMMAND ${AMBD_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/dashboard_test.mjs
                 --ambd $<TARGET_FILE:ambd> --config ${PROJECT_SOURCE_DIR}/config/ambd_compound.json
                 --modules ${AMBD_UI_NODE_MODULES} --out ${CMAKE_CURRENT_BINARY_DIR}/e2e
                 --chromium ${AMBD_CHROMIUM})
set_tests_properties(e2e_dashboard PROPERTIES LABELS e2e TIMEOUT 180)
