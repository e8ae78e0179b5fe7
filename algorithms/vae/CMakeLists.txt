# The World Models VAE: architecture, layers (forward and backward), the network on a batch,
# float inference, and training (Adam, several threads). The GEMMs are Eigen's.
find_package(Threads REQUIRED)
add_library(erm_vae STATIC layers.cpp vae_network.cpp parameters.cpp float_vae.cpp adam.cpp vae_trainer.cpp)
erm_target_defaults(erm_vae)
target_link_libraries(erm_vae PUBLIC erm_base erm_hal_types PRIVATE erm_detection Eigen3::Eigen Threads::Threads)
erm_host_simd(erm_vae)
# Eigen's GEMM takes its packing buffers from the stack when they fit under this limit, else
# from the heap. A single frame's largest (deconv3: 1152 x 64 floats, 295 KB) fits in 512 KiB,
# so float inference allocates nothing per frame; training's larger batches use the heap.
# Whatever thread runs inference needs this much stack on top of its own.
target_compile_definitions(erm_vae PRIVATE EIGEN_STACK_ALLOCATION_LIMIT=524288)
