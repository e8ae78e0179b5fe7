# The nominal-driving dataset file (VAE training data): writer and validating reader. Host-side.
add_library(erm_dataset STATIC dataset_file.cpp)
erm_target_defaults(erm_dataset)
target_link_libraries(erm_dataset PUBLIC erm_hal_types erm_base erm_cli)
