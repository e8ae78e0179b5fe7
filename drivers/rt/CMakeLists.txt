# Optional real-time set-up of the process (Linux): memory locking, stack prefault, SCHED_FIFO,
# CPU affinity. Each step reports what happened; none aborts.
add_library(erm_rt_setup STATIC rt_setup.cpp)
erm_target_defaults(erm_rt_setup)
target_link_libraries(erm_rt_setup PUBLIC erm_base)
