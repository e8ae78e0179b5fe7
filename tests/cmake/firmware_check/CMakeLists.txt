# A fixture for toolchain/cmake/ErmFirmwareCheck.cmake: a firmware library (runtime/node) that
# links a simulator library (sim/plant) only when LINK_SIM is on, through a second firmware
# library, so the check must follow the chain. Configured by run_firmware_check.sh.
cmake_minimum_required(VERSION 3.25)
project(firmware_check LANGUAGES CXX)
option(LINK_SIM "runtime/node links sim/plant (the violation)" OFF)
add_subdirectory(sim/plant)
add_subdirectory(runtime/node)
include(${ERM_SOURCE_DIR}/toolchain/cmake/ErmFirmwareCheck.cmake)
erm_check_firmware_dependencies()
