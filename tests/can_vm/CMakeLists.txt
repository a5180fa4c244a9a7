# SocketCAN against a real kernel CAN stack (label can-vm): this machine's kernel may have no
# CAN, so Debian's kernel boots under qemu with a busybox initramfs that loads can, can-raw, vcan
# and sch_plug, creates vcan0..3 and runs socketcan_vcan_test there (docs/rig-protocol.md, "Transports").
# The kernel package (~70 MB) is downloaded once into AMBD_CAN_VM_DIR and reused.
# The sanitizers' runtimes cannot be linked statically (the asan and tsan presets): there the
# test is not built; the ci and release builds run it.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  return()
endif()
add_executable(socketcan_vcan_test socketcan_vcan_test.cpp)
target_link_libraries(socketcan_vcan_test PRIVATE ambd_rig ambd_warnings GTest::gtest_main)
# The guest has no dynamic loader: everything in the one file (Debian's libgtest-dev is .a).
target_link_options(socketcan_vcan_test PRIVATE -static -pthread)

set(AMBD_CAN_VM_DIR "${CMAKE_BINARY_DIR}/can-vm" CACHE PATH
    "Where the ctest can_vm keeps Debian's kernel, unpacked (downloaded on first use)")
set(AMBD_CAN_VM_TEST ${CMAKE_CURRENT_SOURCE_DIR}/can_vm_test.sh)
add_test(NAME can_vm_kernel COMMAND sh ${AMBD_CAN_VM_TEST} kernel ${AMBD_CAN_VM_DIR})
set_tests_properties(can_vm_kernel PROPERTIES LABELS can-vm FIXTURES_SETUP can_vm_kernel
                                              TIMEOUT 900 COST 5000)
# One emulated CPU (-smp 1): it runs beside the other tests; about 10 s on an idle machine,
# minutes when the cores are busy, hence the timeout (the test asserts no timing).
add_test(NAME can_vm COMMAND sh ${AMBD_CAN_VM_TEST} run $<TARGET_FILE:socketcan_vcan_test>
                             ${AMBD_CAN_VM_DIR})
set_tests_properties(can_vm PROPERTIES LABELS can-vm FIXTURES_REQUIRED can_vm_kernel TIMEOUT 600)
