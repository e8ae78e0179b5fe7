# The front door. `make demo` runs the main job, `make test` the whole test suite.
# Both install what is missing first (toolchain/install-deps.sh: `build` for the demo, `all` for
# the suite), then configure and build. Products land in build/release/bin.

JOBS ?= 2
CMAKE_FLAGS ?= -DERM_WERROR=ON

.PHONY: all deps deps-test release asan aarch64 ecu test test-release test-asan test-aarch64 hil hil-volume fuzz reports demo fresh clean help

all: release

help:
	@echo "make demo   - build (release) and run the main job"
	@echo "make test   - build release, sanitizer and aarch64 trees and run the whole suite"
	@echo "make ecu    - the aarch64 erm-ecu with its manifest and footprint report (build/ecu/report.md)"
	@echo "make hil    - the vcan tests alone (label hil): in the qemu VM, or natively with HIL_NATIVE=1 (vcan0)"
	@echo "make hil-volume - the silence case at volume (1,000 silences, 200 kills) and a 12,000-tick soak with random faults, in the VM (about 90 min)"
	@echo "make fuzz   - every libFuzzer target to 10^6 executions (at most 10 min each), corpus kept in build/fuzz-long"
	@echo "make reports - the detector study (docs/report/detector.md, the thresholds) then the campaign (docs/report/campaign.md): about 45 min"
	@echo "make fresh CMD='make demo' - CMD in a fresh clone inside a fresh Debian 12 root (as CI does)"
	@echo "make release | asan | aarch64 | clean"

deps:
	@toolchain/install-deps.sh build

# Everything the suite needs, before any tree is built: the HIL VM's and the aarch64 tree's too.
deps-test:
	@toolchain/install-deps.sh all

release: deps
	@cmake --preset release $(CMAKE_FLAGS) >/dev/null
	@cmake --build --preset release -j $(JOBS)

asan: deps
	@cmake --preset asan $(CMAKE_FLAGS) >/dev/null
	@cmake --build --preset asan -j $(JOBS)

# The ECU's tree: cross-compiled for aarch64 with the arm64 libraries of a private root
# (toolchain/aarch64/install-sysroot.sh); its tests run under qemu-aarch64 on a Cortex-A53.
aarch64: deps
	@toolchain/install-deps.sh aarch64
	@cmake --preset aarch64 $(CMAKE_FLAGS) >/dev/null
	@cmake --build --preset aarch64 -j $(JOBS)

ecu: deps
	@JOBS=$(JOBS) CMAKE_FLAGS="$(CMAKE_FLAGS)" toolchain/ecu/make-ecu.sh

test-release: release
	@ctest --preset release

# The sanitizer tree runs the unit tests (label "unit").
test-asan: asan
	@ctest --preset asan

# The firmware's suite on aarch64 (label "firmware"); its closed-loop test compares with the
# release tree's erm-sim, so it runs after test-release.
test-aarch64: aarch64 test-release
	@ctest --preset aarch64

test: deps-test
	@$(MAKE) --no-print-directory test-release test-asan test-aarch64

# The vcan hardware-in-the-loop tests (tests/hil): in the VM of toolchain/hil/vm.sh, or with
# HIL_NATIVE=1 on this host's vcan0 (ERM_VCAN_IFACE=vcan0). make test runs them too.
hil: release
	@toolchain/install-deps.sh hil
	@$(if $(HIL_NATIVE),ERM_VCAN_IFACE=vcan0 )ctest --preset release -L hil

# Faults at volume (toolchain/hil/volume.sh): too long for make test; docs/report/hil.md quotes it.
hil-volume: release
	@toolchain/install-deps.sh hil
	@toolchain/hil/volume.sh build/release

# Every parser's libFuzzer target (tests/fuzz/run_all.sh) to a million executions, at most ten
# minutes each; what they find is kept in build/fuzz-long (make test fuzzes each for 10 s).
fuzz: deps-test
	@tests/fuzz/run_all.sh . build/fuzz-long 600 --runs 1000000

# The reports, in order: the detector study calibrates the product's ULe (the thresholds file) that
# the campaign's product column then runs with.
reports: release
	@toolchain/detector-report.sh build/release/bin
	@toolchain/campaign-report.sh build/release/bin

demo: release
	@toolchain/demo.sh build/release/bin

# CMD (default: the README's two commands) in a fresh clone of HEAD inside a fresh Debian 12
# root: a set-up change checked as CI checks it (toolchain/fresh-root.sh --help).
CMD ?= make demo && make test
fresh:
	@toolchain/install-deps.sh fresh
	@toolchain/fresh-root.sh -- '$(CMD)'

clean:
	rm -rf build
