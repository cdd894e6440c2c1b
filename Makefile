# libhandpose - top-level GNU Makefile.
#
#   make                 library (static, shared, pkg-config file) and programs
#   make check           every test: C unit tests, Python cross-checks, cross build
#   make check SANITIZE=1  the C tests under ASan + UBSan
#   make bench           stage timings against OpenCV/numpy/scikit-image
#   make install PREFIX=/usr/local DESTDIR=
#   make CROSS_COMPILE=aarch64-linux-gnu-   the same for the board, in build/aarch64-linux-gnu
#   make deps            install what the above need (apt packages, build/venv)

CROSS_COMPILE ?=
SANITIZE ?= 0
PREFIX ?= /usr/local
DESTDIR ?=

CC := $(CROSS_COMPILE)gcc
AR := $(CROSS_COMPILE)ar

ifeq ($(CROSS_COMPILE),)
  BUILD ?= build
else
  BUILD ?= build/$(patsubst %-,%,$(CROSS_COMPILE))
endif
ifeq ($(SANITIZE),1)
  BUILD := $(BUILD)/sanitize
  SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
endif

VERSION := 0.1.0
V ?= 0
ifeq ($(V),0)
  Q := @
  say = @printf '  %-6s %s\n' $(1) $(2)
else
  Q :=
  say = @:
endif
WARN := -Wall -Wextra -Wpedantic -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes
CFLAGS ?= -O3 -g
ALL_CFLAGS := -std=c99 $(WARN) -ffp-contract=off -fPIC $(SANFLAGS) $(CFLAGS) -Ilib
LDLIBS_M := -lm

LIB_SRC := $(wildcard lib/*.c)
LIB_OBJ := $(patsubst lib/%.c,$(BUILD)/obj/lib/%.o,$(LIB_SRC))
HEADERS := lib/handpose.h lib/hp_config.h
TEST_SRC := $(wildcard tests/test_*.c)
TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
BENCH_BIN := $(patsubst bench/%.c,$(BUILD)/%,$(wildcard bench/*.c))

VENV := build/venv
PY := $(VENV)/bin/python

.PHONY: all lib check check-c check-python check-cross bench db demo install deps deps-apt deps-venv clean image board-test
.DEFAULT_GOAL := all

APP_SRC := app/frame_io.c app/png.c app/db_map.c app/binarize_spec.c app/json_line.c
APP_HDR := app/frame_io.h app/png.h app/db_map.h app/binarize_spec.h app/json_line.h app/clock.h

WRIST_SRC := $(wildcard app/wrist/*.c)
WRIST_HDR := $(wildcard app/wrist/*.h)
WRIST_LIBS := -linih -lgpiod -lusb-1.0 -lpthread $(LDLIBS_M)
WRIST_CFLAGS := -I/usr/include/libusb-1.0

all: lib $(BENCH_BIN) $(BUILD)/hp_sim $(BUILD)/hp_wrist

# Cross-built test binaries run under qemu-user (without -L: with it,
# threaded programs hang).
ifeq ($(CROSS_COMPILE),aarch64-linux-gnu-)
  RUN := qemu-aarch64-static
else
  RUN :=
endif

$(BUILD)/hp_sim: app/hp_sim.c $(APP_SRC) $(APP_HDR) $(BUILD)/libhandpose.a
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -Iapp $< $(APP_SRC) -o $@ $(BUILD)/libhandpose.a $(LDLIBS_M)

# The wrist app: app/hp_wrist.c, its modules in app/wrist/, the library.
$(BUILD)/hp_wrist: app/hp_wrist.c $(WRIST_SRC) $(WRIST_HDR) $(APP_SRC) $(APP_HDR) $(BUILD)/libhandpose.a
	@mkdir -p $(@D)
	$(call say,LD,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $(WRIST_CFLAGS) -Iapp app/hp_wrist.c $(WRIST_SRC) $(APP_SRC) -o $@ $(BUILD)/libhandpose.a $(WRIST_LIBS)

# Wrist module tests (tests/wrist/test_<module>.c): each links every wrist
# module, with the system and library calls its module makes replaced by
# the test's __wrap_ functions (WRAP_<test>).
WRIST_TEST_SRC := $(wildcard tests/wrist/test_*.c)
WRIST_TEST_BIN := $(patsubst tests/wrist/%.c,$(BUILD)/tests/wrist/%,$(WRIST_TEST_SRC))
wrapped = $(foreach f,$(1),-Wl,--wrap=$(f))
WRAP_test_can_out := socket ioctl bind setsockopt fcntl write read close
WRAP_test_maestro := libusb_init libusb_exit libusb_get_device_list libusb_free_device_list \
  libusb_get_device_descriptor libusb_open libusb_close libusb_control_transfer libusb_alloc_transfer \
  libusb_free_transfer libusb_submit_transfer libusb_cancel_transfer libusb_handle_events_timeout_completed
WRAP_test_gpio := gpiod_chip_open_lookup gpiod_chip_close gpiod_chip_get_line gpiod_chip_find_line \
  gpiod_line_request_input_flags gpiod_line_request_output_flags gpiod_line_get_value gpiod_line_set_value \
  gpiod_line_release
WRAP_test_capture_v4l2 := open ioctl mmap munmap poll close
WRAP_test_wrist := gpiod_chip_open_lookup gpiod_chip_close gpiod_chip_find_line gpiod_line_request_input_flags \
  gpiod_line_get_value gpiod_line_release
$(BUILD)/tests/wrist/%: tests/wrist/%.c $(wildcard tests/wrist/*.h) $(WRIST_SRC) $(WRIST_HDR) $(APP_SRC) $(APP_HDR) $(BUILD)/libhandpose.a
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $(WRIST_CFLAGS) -Iapp -Itests $< $(WRIST_SRC) $(APP_SRC) -o $@ \
	  $(call wrapped,$(WRAP_$*)) $(BUILD)/libhandpose.a -lcmocka $(WRIST_LIBS)

lib: $(BUILD)/libhandpose.a $(BUILD)/libhandpose.so $(BUILD)/libhandpose.pc

$(BUILD)/obj/lib/%.o: lib/%.c $(HEADERS) lib/hp_internal.h
	@mkdir -p $(@D)
	$(call say,CC,$<)
	$(Q)$(CC) $(ALL_CFLAGS) -c $< -o $@

$(BUILD)/libhandpose.a: $(LIB_OBJ)
	@rm -f $@
	$(call say,AR,$@)
	$(Q)$(AR) rcs $@ $^

$(BUILD)/libhandpose.so: $(LIB_OBJ)
	$(call say,LD,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -shared -Wl,-soname,libhandpose.so.0 -o $@ $^ $(LDLIBS_M)

# pkg-config file for a prefix: $(call pc_lines,PREFIX)
pc_lines = printf '%s\n' 'prefix=$(1)' 'libdir=$${prefix}/lib' 'includedir=$${prefix}/include' '' \
	  'Name: libhandpose' 'Description: Hand pose features from a back-of-hand camera' \
	  'Version: $(VERSION)' 'Libs: -L$${libdir} -lhandpose' 'Libs.private: -lm' \
	  'Cflags: -I$${includedir}'

$(BUILD)/libhandpose.pc: Makefile
	@mkdir -p $(@D)
	@$(call pc_lines,$(PREFIX)) > $@

# Test binaries link the static library plus the shared test helpers.
$(BUILD)/tests/%: tests/%.c $(wildcard tests/*.h) $(BUILD)/libhandpose.a
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -Itests $< -o $@ $(BUILD)/libhandpose.a -lcmocka $(LDLIBS_M)

# The binarization and search tests once more on the portable build (no
# per-ISA clones, no SIMD passes): the scalar paths must give the same answers.
ifeq ($(CROSS_COMPILE),)
PORTABLE_TESTS := $(BUILD)/tests/portable/test_binarize $(BUILD)/tests/portable/test_search
endif
$(BUILD)/tests/portable/%: tests/%.c $(wildcard tests/*.h) $(LIB_SRC) $(HEADERS) lib/hp_internal.h
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -DHP_CONFIG_NO_TARGET_CLONES -Itests $< $(LIB_SRC) -o $@ -lcmocka $(LDLIBS_M)

# The search test on a build without AVX-512, so that a machine that has it
# still runs the AVX2 pass.
ifeq ($(CROSS_COMPILE),)
AVX2_TESTS := $(BUILD)/tests/avx2/test_search
endif
$(BUILD)/tests/avx2/%: tests/%.c $(wildcard tests/*.h) $(LIB_SRC) $(HEADERS) lib/hp_internal.h
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -DHP_CONFIG_SEARCH_AVX512=0 -Itests $< $(LIB_SRC) -o $@ -lcmocka $(LDLIBS_M)

# The emulated board's test helpers (board/test/), built for the target.
$(BUILD)/board/%: board/test/%.c
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $< -o $@

# Benchmark programs (bench/*.c), linked like the tests.
$(BUILD)/hp_%: bench/hp_%.c bench/bench_util.h $(wildcard tests/*.h) $(BUILD)/libhandpose.a
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -Itests -Ibench $< -o $@ $(BUILD)/libhandpose.a $(LDLIBS_M)

# ---- dependencies ---------------------------------------------------------
APT_PKGS := gcc make pkg-config libcmocka-dev valgrind gcc-aarch64-linux-gnu libc6-dev-arm64-cross \
  libinih-dev libgpiod-dev libusb-1.0-0-dev \
  libcmocka-dev:arm64 libinih-dev:arm64 libgpiod-dev:arm64 libusb-1.0-0-dev:arm64 \
  qemu-user-static qemu-system-arm cpio squashfs-tools kmod
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

deps: deps-apt deps-venv

deps-apt:
	@if ! dpkg --print-foreign-architectures | grep -qx arm64; then \
	  echo "deps: adding the arm64 architecture (the board's libraries)"; \
	  $(SUDO) dpkg --add-architecture arm64 && $(SUDO) apt-get update -qq; \
	fi
	@missing=""; for p in $(APT_PKGS); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "deps: installing$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

deps-venv: $(VENV)/.installed

$(VENV)/.installed: tests/python/requirements.txt
	@echo "deps: Python environment in $(VENV)"
	@command -v python3 >/dev/null || { $(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq python3 python3-venv; }
	@[ -x $(PY) ] || python3 -m venv $(VENV) || { $(SUDO) apt-get install -y -qq python3-venv && python3 -m venv $(VENV); }
	$(VENV)/bin/pip install -q --disable-pip-version-check -r tests/python/requirements.txt
	@touch $@

# ---- tests ----------------------------------------------------------------
# make check: everything; make check SANITIZE=1: the C tests under ASan and
# UBSan only (a sanitized library cannot be loaded into Python).
check: deps
ifeq ($(SANITIZE),1)
	$(MAKE) --no-print-directory check-c
else
	$(MAKE) --no-print-directory check-c
	$(MAKE) --no-print-directory check-c SANITIZE=1
	$(MAKE) --no-print-directory check-python
	$(MAKE) --no-print-directory check-cross
endif

check-c: lib $(TEST_BIN) $(PORTABLE_TESTS) $(AVX2_TESTS) $(WRIST_TEST_BIN)
	@set -e; for t in $(TEST_BIN) $(PORTABLE_TESTS) $(AVX2_TESTS) $(WRIST_TEST_BIN); do echo "== $$t"; $(RUN) $$t; done

check-python: lib $(BUILD)/hp_sim $(BUILD)/hp_wrist
	HP_LIB=$(abspath $(BUILD))/libhandpose.so HP_BUILD=$(BUILD) $(PY) -m pytest -q tests/python tests/e2e

# The board build, and its unit tests under qemu-user (arm64 code on this machine).
check-cross:
	$(MAKE) --no-print-directory CROSS_COMPILE=aarch64-linux-gnu- all check-c

bench: deps $(VENV)/.bench-installed all
	$(PY) bench/bench.py --hp-bench $(BUILD)/hp_bench --json $(BUILD)/bench.json
	$(PY) bench/bench_search.py --build $(BUILD) --json $(BUILD)/bench-search.json

$(VENV)/.bench-installed: bench/requirements.txt $(VENV)/.installed
	$(VENV)/bin/pip install -q --disable-pip-version-check -r bench/requirements.txt
	@touch $@

# ---- the board's image and the emulated board -------------------------------
CROSS_BUILD := build/aarch64-linux-gnu
IMAGE_DB ?= build/hand.hpdb
IMAGE_CONFIG ?= board/can-hand-16.ini

# build/image/: initramfs.cpio.gz and rootfs.squashfs, reproducible
image: deps
	$(MAKE) --no-print-directory CROSS_COMPILE=aarch64-linux-gnu- all
	@[ -f $(IMAGE_DB) ] || $(MAKE) --no-print-directory db
	sh board/mkimage.sh build/image $(CROSS_BUILD) $(IMAGE_DB) $(IMAGE_CONFIG)

# Boots the image with its test in qemu-system-aarch64 (board/board_test.py).
board-test: deps lib
	$(MAKE) --no-print-directory CROSS_COMPILE=aarch64-linux-gnu- all $(CROSS_BUILD)/board/can_sniff $(CROSS_BUILD)/board/v4l2_feed $(CROSS_BUILD)/board/maestro_gadget \
	  $(patsubst build/%,$(CROSS_BUILD)/%,$(TEST_BIN) $(WRIST_TEST_BIN))
	HP_LIB=$(abspath $(BUILD))/libhandpose.so $(PY) board/board_test.py --cross $(CROSS_BUILD)

# ---- database and demo -----------------------------------------------------
DB := build/hand.hpdb
# what the database's bytes depend on: the renderer, poses, builder, format, and the library's features
DB_SRC := $(addprefix db_tools/,hand_model.py render.py poses.py build.py hpdb.py libhandpose.py) $(BUILD)/libhandpose.so

db: $(DB)

$(DB): $(DB_SRC) | deps
	@echo "db: building the default database ($@: 20,448 entries, 3 hand shapes x 3 mounts; about 2 minutes on 2 cores)"
	$(PY) -m db_tools build --out $@

DEMO := build/demo
demo: deps lib $(BUILD)/hp_sim
	@$(MAKE) --no-print-directory db
	@echo "demo: rendering 90 frames of a hand shape that is not in the database (olive skin, checked background, mount off by a few mm and degrees)"
	@rm -rf $(DEMO)/frames && $(PY) -m db_tools render --out $(DEMO)/frames --shape heldout --motion random --frames 90 --tone olive --background checks --seed 7
	@echo "demo: build/hp_sim on every frame (the library's features, tracked exact search, per part the kernel-weighted median of the 256 best, as on the board)"
	@$(BUILD)/hp_sim --db $(DB) --track --blend 256 --parts --csv $(DEMO)/estimate.csv $(DEMO)/frames
	@rm -rf $(DEMO)/dump && mkdir -p $(DEMO)/dump
	@$(BUILD)/hp_sim --db $(DB) --dump $(DEMO)/dump --csv /dev/null $(DEMO)/frames/frame00000.ppm \
	  $(DEMO)/frames/frame00030.ppm $(DEMO)/frames/frame00060.ppm 2>/dev/null
	@echo "demo: scoring against the rendered truth"
	@$(PY) -m db_tools eval --truth $(DEMO)/frames/truth.csv --estimate $(DEMO)/estimate.csv --out $(DEMO)/report --title "make demo: held-out hand, random smooth motion"
	@sed -n '1,30p' $(DEMO)/report/report.md
	@echo "demo: report and plots in $(DEMO)/report/, hp_sim --dump images in $(DEMO)/dump/"
	@echo "demo: random motion (independent joints, fingers often curled out of sight) is the hardest of the six held-out motions;"
	@echo "      all six: build/venv/bin/python -m db_tools accuracy --blend 256 --parts (docs/accuracy.md)"

# ---- install --------------------------------------------------------------
install: lib
	install -d $(DESTDIR)$(PREFIX)/lib $(DESTDIR)$(PREFIX)/include $(DESTDIR)$(PREFIX)/lib/pkgconfig
	install -m 644 $(BUILD)/libhandpose.a $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(BUILD)/libhandpose.so $(DESTDIR)$(PREFIX)/lib/libhandpose.so.$(VERSION)
	ln -sf libhandpose.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/libhandpose.so.0
	ln -sf libhandpose.so.0 $(DESTDIR)$(PREFIX)/lib/libhandpose.so
	install -m 644 $(HEADERS) $(DESTDIR)$(PREFIX)/include/
	$(call pc_lines,$(PREFIX)) > $(DESTDIR)$(PREFIX)/lib/pkgconfig/libhandpose.pc

clean:
	rm -rf $(filter-out build/venv,$(wildcard build/*))
