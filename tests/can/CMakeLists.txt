# The rig protocol seen from outside (docs/rig-protocol.md): the codec's frames through
# standard tools, and the bus-load figures the docs quote.
add_executable(ambd_can_frames can_frames.cpp)
target_link_libraries(ambd_can_frames PRIVATE ambd_rig ambd_warnings)

# config/rig.dbc through a standard DBC parser (canmatrix; cantools is not in Debian 12) and
# the codec's frames through python-can's candump-log reader, both ways: canmatrix decodes
# what the codec encoded and encodes the same bytes back; the CRCs are recomputed
# independently. Debian's python3 (its python3-canmatrix and python3-can).
add_test(NAME can_dbc_roundtrip
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dbc_roundtrip_test.py
                 $<TARGET_FILE:ambd_can_frames> ${PROJECT_SOURCE_DIR}/config/rig.dbc
                 ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(can_dbc_roundtrip PROPERTIES LABELS can TIMEOUT 120)

# docs/rig-protocol.md quotes the bus-load table this build computes, digit for digit.
add_test(NAME can_docs_bus_load
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs_bus_load_test.py
                 $<TARGET_FILE:ambd_can_frames> ${PROJECT_SOURCE_DIR}/docs/rig-protocol.md)
set_tests_properties(can_docs_bus_load PROPERTIES LABELS "can;docs")

# The generator refuses a DBC the codec could not honour, naming file and line.
add_test(NAME can_dbc_generator
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/dbc_generator_test.py
                 ${PROJECT_SOURCE_DIR}/tools/rig_dbc_header.py ${PROJECT_SOURCE_DIR}/config/rig.dbc
                 ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(can_dbc_generator PROPERTIES LABELS can)

# amb-rig-sim (daemon/rigsim): its firmware's state machine on an injected clock, and the
# emulator's process through the protocol as ambd's end of the UDP tunnel sees it.
add_executable(ambd_rigsim_tests rig_firmware_test.cpp rig_sim_protocol_test.cpp)
target_link_libraries(ambd_rigsim_tests PRIVATE ambd_rigsim ambd_warnings ambd_test_source_tree
                                                GTest::gtest_main)
target_compile_definitions(ambd_rigsim_tests PRIVATE AMB_RIG_SIM="$<TARGET_FILE:amb-rig-sim>")
add_dependencies(ambd_rigsim_tests amb-rig-sim)
gtest_discover_tests(ambd_rigsim_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS can TIMEOUT 120)
