# The safetensors file format (huggingface/safetensors): a validating reader and a writer whose
# bytes match the Python library's. Generic over tensors; host-side (allocates, reads files).
add_library(erm_safetensors STATIC dtype.cpp safetensors_read.cpp safetensors_write.cpp)
erm_target_defaults(erm_safetensors)
target_link_libraries(erm_safetensors PUBLIC erm_cli)
