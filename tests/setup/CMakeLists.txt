# The installer's failure paths (label "setup"): toolchain/install-deps.sh and its steps with
# stand-ins for apt-get and dpkg, in a scratch copy of toolchain/ (nothing is installed).
add_test(NAME setup_install_deps COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install_deps.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(setup_install_deps PROPERTIES LABELS "setup")
