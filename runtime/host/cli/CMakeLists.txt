# Shared plumbing of the host tools (erm-model, erm-bench, erm-sim, erm-ecu's CLI): option
# parsing and --help, JSON output, order statistics, number files, one-line error reporting,
# a JSON reader, PNG files and a small drawing kit, a progress bar, line charts; output files
# written whole or not at all, input files checked and capped, values in messages escaped and cut.
# Never linked into the tick path.
# Debian's libpng-dev (figures, camera frames); GLOBAL so the tests can write odd PNG kinds too.
find_package(PNG REQUIRED GLOBAL)
find_package(ZLIB REQUIRED)  # libpng's own: the IDAT stream is inflated first, bounded (png_io.cpp)
add_library(erm_cli STATIC args.cpp json_writer.cpp json_value.cpp summary_stats.cpp number_file.cpp
  tool_main.cpp subcommands.cpp png_io.cpp progress_bar.cpp chart.cpp atomic_output.cpp
  input_file.cpp)
erm_target_defaults(erm_cli)
target_link_libraries(erm_cli PUBLIC erm_base erm_hal_types erm_file_driver PRIVATE PNG::PNG ZLIB::ZLIB)
