# CANopen over a real SocketCAN stack (vcan0). Runs directly where vcan0 is up, otherwise in a
# qemu VM (run-in-vm.sh). Labels: vcan (the suite, ~30 s with the VM boot, part of `make test`
# where the VM can run), vcan-long (the 60 s robot-time soak over vcan, minutes in TCG).
if(NOT KRCELL_WITH_CAN OR NOT TARGET krcell_canopen)
  return()
endif()
add_executable(canopen_vcan_tests canopen_vcan_test.cpp)
target_link_libraries(canopen_vcan_tests PRIVATE krcell_canopen krcell_warnings GTest::gtest_main)

# The canopen + digin plugins through the production loader on vcan0.
add_executable(canopen_vcan_plugin_tests plugin_vcan_test.cpp)
target_link_libraries(canopen_vcan_plugin_tests PRIVATE krcell_io krcell_warnings
                      GTest::gtest_main)
add_dependencies(canopen_vcan_plugin_tests krcell_plugin_canopen krcell_plugin_digin krcell)

add_test(NAME canopen_vcan
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-vcan-suite.sh $<TARGET_FILE:canopen_vcan_tests>
                 $<TARGET_FILE:krcell-canopen-sim> $<TARGET_FILE:canopen_vcan_plugin_tests>
                 $<TARGET_FILE:krcell>)
set_tests_properties(canopen_vcan PROPERTIES LABELS "vcan;canopen" TIMEOUT 240
                     RUN_SERIAL TRUE)

# 10 nodes x 4 PDOs at a 4 ms SYNC for 60 s of robot time over vcan0 (virtual clock).
add_executable(canopen_vcan_long_tests long_vcan_test.cpp)
target_link_libraries(canopen_vcan_long_tests PRIVATE krcell_canopen krcell_warnings
                      GTest::gtest_main)
add_test(NAME canopen_vcan_long
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-vcan.sh --timeout 1500
                 $<TARGET_FILE:canopen_vcan_long_tests>)
set_tests_properties(canopen_vcan_long PROPERTIES LABELS "vcan-long;soak;canopen" TIMEOUT 1600
                     RUN_SERIAL TRUE)
