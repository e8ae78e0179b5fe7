# The safetensors file format (huggingface/safetensors): a validating reader and a writer whose
# bytes match the Python library's. Generic over tensors; host-side (allocates, reads files).
add_library(erm_safetensors STATIC dtype.cpp safetensors_read.cpp safetensors_write.cpp)
erm_target_defaults(erm_safetensors)
target_link_libraries(erm_safetensors PUBLIC erm_cli)

# The VAE's parameters (and training checkpoints) in safetensors under the PyTorch port's names.
add_library(erm_vae_file STATIC vae_file.cpp)
erm_target_defaults(erm_vae_file)
target_link_libraries(erm_vae_file PUBLIC erm_safetensors erm_vae)

# The int8 model blob written to disk (the firmware's reader is runtime/model_io).
add_library(erm_int8_write STATIC int8_write.cpp)
erm_target_defaults(erm_int8_write)
target_link_libraries(erm_int8_write PUBLIC erm_int8 erm_base PRIVATE erm_cli)

# The host's observation model: the int8 VAE as the firmware loads it, or the float VAE.
add_library(erm_observation_loader STATIC observation_loader.cpp)
erm_target_defaults(erm_observation_loader)
target_link_libraries(erm_observation_loader PUBLIC erm_executive PRIVATE erm_ecu_model erm_vae erm_vae_file erm_int8_file erm_cli)
