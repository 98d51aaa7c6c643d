# Layer 3 (adapter): child processes and shutdown signals for the executables. The
# mission supervisor starts the simulator and the robot nodes (ProcessGroup); every
# main loop stops cleanly on SIGINT/SIGTERM (ShutdownSignal). Linux only.
cartomatic_library(cartomatic_process LAYER adapter
  SOURCES
    process_group.cpp
    shutdown_signal.cpp
  PUBLIC_DEPS cartomatic_core)

add_unit_test(NAME process_process_group_test SOURCES process_group_test.cpp
  DEPS cartomatic_process LABELS process)
add_unit_test(NAME process_shutdown_signal_test SOURCES shutdown_signal_test.cpp
  DEPS cartomatic_process LABELS process)
