# The front door. `make demo` runs the main job, `make test` the whole test suite.
# Both install missing Debian packages first (toolchain/install-deps.sh), then configure and build.
# Products land in build/release/bin.

JOBS ?= 2
CMAKE_FLAGS ?= -DERM_WERROR=ON

.PHONY: all deps release asan test test-release test-asan hil demo clean help

all: release

help:
	@echo "make demo   - build (release) and run the main job"
	@echo "make test   - build release and sanitizer trees and run the whole suite"
	@echo "make hil    - the vcan tests alone (label hil): in the qemu VM, or natively with HIL_NATIVE=1 (vcan0)"
	@echo "make release | asan | clean"

deps:
	@toolchain/install-deps.sh

release: deps
	@cmake --preset release $(CMAKE_FLAGS) >/dev/null
	@cmake --build --preset release -j $(JOBS)

asan: deps
	@cmake --preset asan $(CMAKE_FLAGS) >/dev/null
	@cmake --build --preset asan -j $(JOBS)

test-release: release
	@ctest --preset release

# The sanitizer tree runs the unit tests (label "unit").
test-asan: asan
	@ctest --preset asan

test: test-release test-asan

# The vcan hardware-in-the-loop tests (tests/hil): in the VM of toolchain/hil/vm.sh, or with
# HIL_NATIVE=1 on this host's vcan0 (ERM_VCAN_IFACE=vcan0). make test runs them too.
hil: release
	@toolchain/install-deps.sh --hil
	@$(if $(HIL_NATIVE),ERM_VCAN_IFACE=vcan0 )ctest --preset release -L hil

demo: release
	@toolchain/demo.sh build/release/bin

clean:
	rm -rf build
