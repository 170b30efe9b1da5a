# Thin front to CMake. All real build logic lives in CMakeLists.txt and cmake/.
#
#   make            configure build/ (RelWithDebInfo) if needed, then build with 2 jobs
#   make test       build, then run every test with ctest
#   make bench      build, then run bench/run (libvtm against the hand-written IDAS floor)
#   make install    build and install into $(PREFIX) (default /usr/local); honours DESTDIR
#   make asan       separate tree build-asan/ with -fsanitize=address,undefined; run ctest there
#   make fuzz       build-fuzz/ with clang + libFuzzer, run every harness of tests/fuzz for
#                   FUZZ_SECONDS (default 600) each, two at a time (scripts/fuzz)
#   make docs       regenerate docs/types.md from `vtm types --markdown`
#   make clean      remove build/, build-asan/ and build-fuzz/ (not _deps/, which scripts/setup fills)

BUILD      ?= build
ASAN_BUILD ?= build-asan
BUILD_TYPE ?= RelWithDebInfo
PREFIX     ?= /usr/local
DESTDIR    ?=
JOBS       ?= 2
CMAKE      ?= cmake
CTEST      ?= ctest

# Quieter output from the make that CMake's generator runs underneath.
MAKEFLAGS += --no-print-directory
# Under `make -jN` CMake's own make joins our jobserver; otherwise ask for $(JOBS) jobs.
JOBS_FLAG = $(if $(findstring jobserver,$(MAKEFLAGS)),,-j $(JOBS))

ASAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer

# Configure when build/ has no cache yet, and again when scripts/setup has (re)built the
# optimised SUNDIALS, so that a tree first configured against the system SUNDIALS switches
# over. (A stamp of our own: CMake leaves CMakeCache.txt untouched when nothing changed.)
SUNDIALS_MARKER := $(wildcard _deps/sundials/.built-6.4.1)
CONFIGURED      := $(BUILD)/.vtm-configured

.PHONY: all build test bench install clean asan docs fuzz force-configure

all: build

$(CONFIGURED): $(SUNDIALS_MARKER) $(if $(wildcard $(BUILD)/CMakeCache.txt),,force-configure)
	$(CMAKE) -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)
	@touch $@

build: $(CONFIGURED)
	$(CMAKE) --build $(BUILD) $(JOBS_FLAG)

test: build
	$(CTEST) --test-dir $(BUILD) --output-on-failure -j $(JOBS)

bench: build
	VTM_BUILD_DIR=$(BUILD) bench/run

# The plugin search path compiled into libvtm depends on the prefix, so configure with it.
install: $(CONFIGURED)
	$(CMAKE) -S . -B $(BUILD) -DCMAKE_INSTALL_PREFIX=$(PREFIX)
	$(CMAKE) --build $(BUILD) $(JOBS_FLAG)
	DESTDIR="$(DESTDIR)" $(CMAKE) --install $(BUILD)

asan:
	$(CMAKE) -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug \
	    -DCMAKE_C_FLAGS="$(ASAN_FLAGS)" \
	    -DCMAKE_EXE_LINKER_FLAGS="$(ASAN_FLAGS)" \
	    -DCMAKE_SHARED_LINKER_FLAGS="$(ASAN_FLAGS)" \
	    -DCMAKE_MODULE_LINKER_FLAGS="$(ASAN_FLAGS)"
	$(CMAKE) --build $(ASAN_BUILD) $(JOBS_FLAG)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
	    $(CTEST) --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS)

FUZZ_SECONDS ?= 600
fuzz:
	FUZZ_SECONDS=$(FUZZ_SECONDS) scripts/fuzz

# Written to a temporary file first so that a failing vtm leaves docs/types.md intact.
docs: build
	@if [ -x $(BUILD)/cli/vtm ]; then \
	    mkdir -p docs && \
	    plugins=$$(for p in $(BUILD)/plugins/*.so; do [ -e "$$p" ] && printf -- '--plugin %s ' "$$p"; done); \
	    { $(BUILD)/cli/vtm types --markdown $$plugins > docs/types.md.tmp || { rm -f docs/types.md.tmp; exit 1; }; } && \
	    mv docs/types.md.tmp docs/types.md && echo "docs/types.md updated"; \
	else \
	    echo "docs: $(BUILD)/cli/vtm not built yet, nothing to do"; \
	fi

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) build-fuzz
