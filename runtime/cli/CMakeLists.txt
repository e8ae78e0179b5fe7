# Shared plumbing of the host tools (erm-model, erm-bench, erm-sim, erm-ecu's CLI): option
# parsing and --help, JSON output, order statistics, number files, one-line error reporting.
# Never linked into the tick path.
add_library(erm_cli STATIC args.cpp json_writer.cpp summary_stats.cpp number_file.cpp tool_main.cpp
  subcommands.cpp)
erm_target_defaults(erm_cli)
