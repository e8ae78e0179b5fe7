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
    # GCC 12 at -O3 reports impossible memcpy overlaps inside std::string's operator+ (GCC bug
    # 105329); fixed in GCC 13.
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>
    $<$<BOOL:${ERM_WERROR}>:-Werror>)
endfunction()

# The VAE's float GEMMs are the host's heaviest work (training): on the host they use every SIMD
# extension the build machine has (AVX2/AVX-512 through Eigen). Off when cross-compiling: the
# ECU toolchain file sets its own -mcpu.
if(CMAKE_CROSSCOMPILING)
  set(erm_native_default OFF)
else()
  set(erm_native_default ON)
endif()
option(ERM_NATIVE_SIMD "Compile the VAE's float kernels for the build machine's CPU (-march=native)" ${erm_native_default})

function(erm_host_simd target)
  if(ERM_NATIVE_SIMD)
    # GCC 12 reports its own AVX-512 intrinsics (the _mm*_undefined_* self-initialisation,
    # inlined into Eigen's GEMM) as "(may be) used uninitialized"; nothing of ours is involved.
    target_compile_options(${target} PRIVATE -march=native -Wno-maybe-uninitialized -Wno-uninitialized)
  endif()
endfunction()
