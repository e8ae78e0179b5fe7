# The firmware image: erm-ecu and every project target it links (hal, the tick path's
# algorithms, drivers, runtime). Every object of it is compiled as an ECU's is, on every build
# (host, sanitizer and aarch64 trees alike):
#   -fno-exceptions -fno-rtti  errors are values (base::Status, base::Expected); a `throw`, `try`
#                              or dynamic_cast anywhere in the image is a compile error;
#   -Wstack-usage=BOUND        no function's frame may exceed ERM_STACK_FRAME_BOUND bytes, nor be
#                              unbounded (alloca, variable-length arrays): an error with -Werror;
#   -fcallgraph-info=su        the compiler's call graph with each function's frame (a .ci file
#                              beside each object), for the footprint report's stack along the
#                              tick's call path (toolchain/ecu/stack_report.py).
# Sanitizer trees keep only -fno-exceptions (and the call graph): see below.
# Applied here to the closure, once, so no module can forget it; the list of the image's
# targets is written to <build>/firmware_image.txt for the test that checks every compile
# command of them (tests/cmake/check_firmware_flags.py).

set(ERM_STACK_FRAME_BOUND 8192 CACHE STRING "Largest stack frame of any firmware function, bytes (-Wstack-usage)")

# `out`: `target` and every project target it reaches through its link libraries.
function(_erm_link_closure target out)
  set(closure ${target})
  set(todo ${target})
  while(todo)
    list(POP_FRONT todo current)
    foreach(property LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
      get_target_property(deps ${current} ${property})
      foreach(dep IN LISTS deps)
        string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" dep "${dep}")
        if(NOT TARGET ${dep} OR dep IN_LIST closure)
          continue()
        endif()
        get_target_property(imported ${dep} IMPORTED)
        if(NOT imported)
          list(APPEND closure ${dep})
          list(APPEND todo ${dep})
        endif()
      endforeach()
    endforeach()
  endwhile()
  set(${out} ${closure} PARENT_SCOPE)
endfunction()

function(erm_firmware_image root)
  _erm_link_closure(${root} image)
  set(compiled "")
  foreach(target IN LISTS image)
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "INTERFACE_LIBRARY")
      continue()
    endif()
    # Sanitizer trees keep RTTI and leave the frame bound out: UBSan's vptr check needs every
    # polymorphic class's typeinfo, and the red zones pad every frame.
    target_compile_options(${target} PRIVATE -fno-exceptions -fcallgraph-info=su
      $<$<NOT:$<BOOL:${ERM_SANITIZE}>>:-fno-rtti -Wstack-usage=${ERM_STACK_FRAME_BOUND}>)
    list(APPEND compiled ${target})
  endforeach()
  list(SORT compiled)
  list(JOIN compiled "\n" lines)
  file(WRITE ${PROJECT_BINARY_DIR}/firmware_image.txt "${lines}\n")
  list(LENGTH compiled count)
  message(STATUS "erm: the firmware image (${root}): ${count} targets, without exceptions and RTTI")
endfunction()
