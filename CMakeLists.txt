cmake_minimum_required(VERSION 3.25)
project(erm VERSION 0.1.0 DESCRIPTION "Emergency-response monitor" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Products (erm-model, erm-bench, ...) land in <build>/bin; test executables in <build>/tests.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

include(toolchain/cmake/ErmTargets.cmake)

# Debian's packages only (toolchain/install-deps.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt 2.7 REQUIRED)

# Dependencies point downwards: runtime -> algorithms -> hal/base; drivers -> hal; sim -> hal.
# runtime/host (the tools' plumbing) and sim may use the firmware's targets, never the reverse.
add_subdirectory(hal)
add_subdirectory(algorithms)
add_subdirectory(drivers)
add_subdirectory(runtime)
add_subdirectory(sim)

# No firmware target may link a host or simulator target (runtime/host, sim, tests).
include(toolchain/cmake/ErmFirmwareCheck.cmake)
erm_check_firmware_dependencies()
# ... and the image erm-ecu is built from compiles as an ECU's: no exceptions, no RTTI, bounded frames.
include(toolchain/cmake/ErmFirmwareImage.cmake)
erm_firmware_image(erm-ecu)

include(CTest)
if(BUILD_TESTING)
  find_package(Catch2 2 REQUIRED)
  add_subdirectory(tests)
endif()
