# gendp — the two commands are `make setup` and `make test`.
SHELL := /bin/bash
BUILD ?= build
ASAN_BUILD ?= build-asan
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

# Every Debian package the project builds, tests or trains with. libopenblas0-pthread keeps
# libtorch off the reference BLAS (~10x slower training).
DEB_PACKAGES := build-essential cmake ninja-build pkg-config git clang-format python3 file ccache valgrind \
  libeigen3-dev libxsimd-dev \
  libopencv-dev libbullet-dev liburdfdom-dev liburdfdom-headers-dev \
  cyclonedds-dev cyclonedds-tools \
  libtorch-dev libopenblas0-pthread \
  libhdf5-dev \
  libcli11-dev libyaml-cpp-dev nlohmann-json3-dev libspdlog-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  g++-aarch64-linux-gnu qemu-user

FORMAT_DIRS := core kernels platform sim_bullet train tools tests

.PHONY: setup deps configure build test test-sanitize bench timing-check demo reproduce format format-check check-aarch64 clean

setup: deps build

# Idempotent: installs only what dpkg does not already report as installed.
deps:
	@missing=$$(for p in $(DEB_PACKAGES); do \
	    dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || echo $$p; \
	  done); \
	if [ -n "$$missing" ]; then \
	  echo "installing: $$missing"; \
	  SUDO=$$( [ $$(id -u) -eq 0 ] || echo sudo ); \
	  $$SUDO apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -q $$missing; \
	else echo "all $(words $(DEB_PACKAGES)) Debian packages present"; fi

configure:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# Kernels, core, platform and their unit tests under AddressSanitizer + UBSan.
test-sanitize:
	cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGENDP_SANITIZE=ON
	cmake --build $(ASAN_BUILD) -j $(JOBS) --target unit_tests
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS) -L unit

# Single-threaded Google Benchmark runs; JSON and the command line go to results/bench/.
bench: build
	@mkdir -p results/bench
	@for b in $(BUILD)/bench/*_bench; do \
	  name=$$(basename $$b); \
	  cmd="$$b --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_out=results/bench/$$name.json --benchmark_out_format=json"; \
	  echo "$$cmd"; echo "$$cmd" > results/bench/$$name.cmd; \
	  OMP_NUM_THREADS=1 $$cmd || exit 1; \
	done
	python3 tests/bench/summarize.py results/bench

# Instruction counts (valgrind callgrind) of one step over many frames: the worst case and
# the spread, independent of machine load. Each build/timing/*_timing program zeroes and
# dumps callgrind's counters around every frame; tests/timing/run.py checks the spread.
# valgrind 3.19 cannot decode AVX-512, so the timing build targets x86-64-v3 (AVX2 + FMA,
# the widest ISA valgrind runs) instead of -march=native; on other CPUs it builds natively.
TIMING_BUILD ?= build-timing
TIMING_ARCH := $(shell grep -q avx512f /proc/cpuinfo 2>/dev/null && echo "-DGENDP_NATIVE=OFF -DCMAKE_CXX_FLAGS=-march=x86-64-v3")
timing-check:
	cmake -S . -B $(TIMING_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DGENDP_WITH_TORCH=OFF \
	  -DGENDP_WITH_BULLET=OFF -DGENDP_BENCH=OFF $(TIMING_ARCH)
	cmake --build $(TIMING_BUILD) -j $(JOBS) --target $$(cd tests/timing && ls *_timing.cpp | sed 's/.cpp$$//')
	python3 tests/timing/run.py $(TIMING_BUILD)/timing results/timing $(TIMING_ARGS)

# The main job: the bundled Hang Mug policy on unseen mugs in the twin (no downloads).
# Prints each outcome and the stage latency; writes results/demo/{eval.md,eval.json},
# videos/ and the semantic-field pictures (field/). CI runs DEMO_EPISODES=1.
DEMO_POLICY ?= policies/hang_mug.safetensors
DEMO_EPISODES ?= 3
demo: build
	@test -f $(DEMO_POLICY) || { echo "demo: $(DEMO_POLICY) missing (make reproduce trains it)"; exit 1; }
	$(BUILD)/bin/gendp eval --policy $(DEMO_POLICY) --split test --episodes $(DEMO_EPISODES) \
	  --seed-start 200000 --videos 1 --out results/demo

# The whole twin experiment (demonstrations, training, evaluation, table): hours; resumable.
reproduce: build
	GENDP=$(BUILD)/bin/gendp scripts/reproduce.sh

format:
	find $(FORMAT_DIRS) -name '*.h' -o -name '*.cpp' | xargs clang-format -i

format-check:
	find $(FORMAT_DIRS) -name '*.h' -o -name '*.cpp' | xargs clang-format --dry-run --Werror

# Fixed-point kernels cross-built for aarch64, run under qemu-user, hashes compared.
check-aarch64:
	bash tests/aarch64/check.sh

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(TIMING_BUILD)
