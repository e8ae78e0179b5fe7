# The VAE in int8 (TFLite's scheme): the model and its arithmetic, the quantiser (float model +
# calibration frames -> int8 model), the deployable blob, and the inference kernels.
add_library(erm_int8 STATIC int8_model.cpp model_blob.cpp int8_vae.cpp epilogue.cpp gemm_reference.cpp gemm_dispatch.cpp)
erm_target_defaults(erm_int8)
target_link_libraries(erm_int8 PUBLIC erm_base erm_hal_types PRIVATE erm_detection)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  # Per-file ISA flags: the dispatcher picks at run time, so the library runs on any x86-64.
  target_sources(erm_int8 PRIVATE gemm_avx2.cpp gemm_avx512_vnni.cpp)
  set_source_files_properties(gemm_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
  set_source_files_properties(gemm_avx512_vnni.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512vnni")
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  # The dot-product kernel enables +dotprod per function; the dispatcher checks HWCAP_ASIMDDP.
  target_sources(erm_int8 PRIVATE gemm_neon.cpp)
endif()

# The quantiser runs the float network: host-side, separate from what the firmware links.
add_library(erm_int8_quantizer STATIC quantizer.cpp)
erm_target_defaults(erm_int8_quantizer)
target_link_libraries(erm_int8_quantizer PUBLIC erm_int8 PRIVATE erm_vae)
