#pragma once
// erm-bench subcommands: one function per benchmark, given the arguments after its name.

namespace erm::bench {

int detect_bench(int argc, const char* const* argv);
int bo_bench(int argc, const char* const* argv);
int sim_bench(int argc, const char* const* argv);
int vae_bench(int argc, const char* const* argv);
int train_bench(int argc, const char* const* argv);
int tick_bench(int argc, const char* const* argv);

}  // namespace erm::bench
