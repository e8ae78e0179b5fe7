# The safetensors file format (huggingface/safetensors): a validating reader and a writer whose
# bytes match the Python library's. Generic over tensors; host-side (allocates, reads files).
add_library(erm_safetensors STATIC dtype.cpp safetensors_read.cpp safetensors_write.cpp)
erm_target_defaults(erm_safetensors)
target_link_libraries(erm_safetensors PUBLIC erm_cli)

# The VAE's parameters (and training checkpoints) in safetensors under the PyTorch port's names.
add_library(erm_vae_file STATIC vae_file.cpp)
erm_target_defaults(erm_vae_file)
target_link_libraries(erm_vae_file PUBLIC erm_safetensors erm_vae)

# The int8 model blob (.ermq) on disk.
add_library(erm_int8_file STATIC int8_file.cpp)
erm_target_defaults(erm_int8_file)
target_link_libraries(erm_int8_file PUBLIC erm_int8 erm_cli)
