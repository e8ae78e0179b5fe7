// A qemu TCG plugin (qemu-user 7.2, plugin API version 1) that counts the guest's executed
// instructions and, at erm-bench's markers (tests/bench/instruction_marker.hpp), writes the
// count between a begin and an end marker: one "TAG INSTRUCTIONS" line each, into the file
// given as out=FILE. Every translated block adds its instruction count when it runs (an inline
// add, no callback), so the figure is exact and the same on every run of the same binary.
//
// Debian ships qemu with plugin support but without qemu-plugin.h: the few declarations used
// are written out below, from the API's documentation (include/qemu/qemu-plugin.h, v1).
// Build (host compiler): g++ -O2 -shared -fPIC -o qemu_insn_plugin.so qemu_insn_plugin.cpp
// Use: qemu-aarch64 -plugin ./qemu_insn_plugin.so,out=insns.txt PROGRAM --marks ...

#include <cstdint>
#include <cstdio>
#include <cstring>

#include "tests/bench/instruction_marker.hpp"

extern "C" {
using qemu_plugin_id_t = std::uint64_t;
struct qemu_plugin_tb;
struct qemu_info_t;
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
using tb_trans_cb = void (*)(qemu_plugin_id_t, qemu_plugin_tb*);
using syscall_cb = void (*)(qemu_plugin_id_t, unsigned int vcpu, std::int64_t number, std::uint64_t a1,
                            std::uint64_t a2, std::uint64_t a3, std::uint64_t a4, std::uint64_t a5,
                            std::uint64_t a6, std::uint64_t a7, std::uint64_t a8);
using atexit_cb = void (*)(qemu_plugin_id_t, void*);
void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, tb_trans_cb cb);
std::size_t qemu_plugin_tb_n_insns(const qemu_plugin_tb* tb);
void qemu_plugin_register_vcpu_tb_exec_inline(qemu_plugin_tb* tb, qemu_plugin_op op, void* ptr, std::uint64_t imm);
void qemu_plugin_register_vcpu_syscall_cb(qemu_plugin_id_t id, syscall_cb cb);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, atexit_cb cb, void* userdata);
void qemu_plugin_outs(const char* string);

[[gnu::visibility("default")]] extern const int qemu_plugin_version;
[[gnu::visibility("default")]] int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t* info, int argc,
                                                       char** argv);
}

namespace {

// The guest's system-call numbers are the guest's: prctl is 167 on aarch64 (the host's SYS_prctl
// would be x86-64's 157).
constexpr std::int64_t kGuestPrctl = 167;

// Single-threaded guests only (erm-bench tick is): the inline add is not atomic across vCPUs.
std::uint64_t g_instructions = 0;
std::uint64_t g_begin = 0;
std::FILE* g_out = nullptr;

void on_translate(qemu_plugin_id_t, qemu_plugin_tb* tb) {
  qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &g_instructions, qemu_plugin_tb_n_insns(tb));
}

void on_syscall(qemu_plugin_id_t, unsigned int, std::int64_t number, std::uint64_t a1, std::uint64_t a2, std::uint64_t,
                std::uint64_t, std::uint64_t, std::uint64_t, std::uint64_t, std::uint64_t) {
  if (number != kGuestPrctl) return;
  if (a1 == static_cast<std::uint64_t>(erm::bench::kMarkerBegin)) g_begin = g_instructions;
  if (a1 == static_cast<std::uint64_t>(erm::bench::kMarkerEnd))
    std::fprintf(g_out, "%llu %llu\n", static_cast<unsigned long long>(a2),
                 static_cast<unsigned long long>(g_instructions - g_begin));
}

void on_exit(qemu_plugin_id_t, void*) {
  char line[96];
  std::snprintf(line, sizeof line, "qemu_insn_plugin: %llu guest instructions in all\n",
                static_cast<unsigned long long>(g_instructions));
  qemu_plugin_outs(line);
  if (g_out != nullptr) std::fclose(g_out);
}

}  // namespace

extern "C" {
const int qemu_plugin_version = 1;

int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t*, int argc, char** argv) {
  for (int i = 0; i < argc; ++i)
    if (std::strncmp(argv[i], "out=", 4) == 0) g_out = std::fopen(argv[i] + 4, "w");
  if (g_out == nullptr) {
    qemu_plugin_outs("qemu_insn_plugin: give out=FILE (a writable file)\n");
    return -1;
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
  qemu_plugin_register_vcpu_syscall_cb(id, on_syscall);
  qemu_plugin_register_atexit_cb(id, on_exit, nullptr);
  return 0;
}
}
