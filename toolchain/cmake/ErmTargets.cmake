# Shared settings for every erm target: include root, warnings, optional -Werror.
# One function so each module's CMakeLists.txt stays three lines long.

option(ERM_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(ERM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

if(ERM_SANITIZE)
  # Global, so that every object (and the test support's allocation counter) agrees.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

function(erm_target_defaults target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(${target} INTERFACE ${PROJECT_SOURCE_DIR})
    return()
  endif()
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wconversion -Wshadow
    # Sanitizer instrumentation confuses GCC 12's flow analysis into false "may be used
    # uninitialized" reports inside libstdc++ (std::function, <regex>); the sanitizers
    # themselves check that property at run time.
    $<$<BOOL:${ERM_SANITIZE}>:-Wno-maybe-uninitialized>
    $<$<BOOL:${ERM_WERROR}>:-Werror>)
endfunction()
