# mk/tests.mk - make check: the C unit tests (plain, then under ASan and
# UBSan), the compile-time configuration's checks, the Python
# cross-checks and end-to-end tests, and the board build's tests under
# qemu-user.

TEST_SRC := $(wildcard tests/test_*.c)
TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
DEPFILES += $(TEST_BIN:=.d)

.PHONY: check check-c check-config check-symbols check-python check-lint check-install check-cross check-extras

# Test binaries link the static library plus the shared test helpers.
# (Static pattern rules: GNU make 4.4 would otherwise take this rule for a
# wrist test whose objects are not built yet.)
$(TEST_BIN): $(BUILD)/tests/%: tests/%.c $(BUILD)/libhandpose.a
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -Itests $< -o $@ $(BUILD)/libhandpose.a -lcmocka $(LDLIBS_M)

# The binarization and search tests once more on the portable build (no
# per-ISA clones, no SIMD kernels): the scalar paths alone give the same
# answers. And the search test on a build without AVX-512, so that a
# machine that has it still runs the AVX2 kernels as the search's own.
ifeq ($(CROSS_COMPILE),)
PORTABLE_TESTS := $(BUILD)/tests/portable/test_binarize $(BUILD)/tests/portable/test_search
AVX2_TESTS := $(BUILD)/tests/avx2/test_search
DEPFILES += $(PORTABLE_TESTS:=.d) $(AVX2_TESTS:=.d)
endif
$(BUILD)/tests/portable/%: tests/%.c $(LIB_SRC)
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -DHP_CONFIG_NO_TARGET_CLONES -Itests $< $(LIB_SRC) -o $@ -lcmocka $(LDLIBS_M)
$(BUILD)/tests/avx2/%: tests/%.c $(LIB_SRC)
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -DHP_CONFIG_SEARCH_AVX512=0 -Itests $< $(LIB_SRC) -o $@ -lcmocka $(LDLIBS_M)

# Wrist module tests (tests/wrist/test_<module>.c): each links every wrist
# module, with the system and library calls its module makes replaced by
# the test's __wrap_ functions (WRAP_<test>).
WRIST_TEST_SRC := $(wildcard tests/wrist/test_*.c)
WRIST_TEST_BIN := $(patsubst tests/wrist/%.c,$(BUILD)/tests/wrist/%,$(WRIST_TEST_SRC))
DEPFILES += $(WRIST_TEST_BIN:=.d)
wrapped = $(foreach f,$(1),-Wl,--wrap=$(f))
WRAP_test_can_out := socket ioctl bind setsockopt fcntl write read close
WRAP_test_maestro := libusb_init libusb_exit libusb_get_device_list libusb_free_device_list \
  libusb_get_device_descriptor libusb_open libusb_close libusb_control_transfer libusb_alloc_transfer \
  libusb_free_transfer libusb_submit_transfer libusb_cancel_transfer libusb_handle_events_timeout_completed
WRAP_test_gpio := wr_gpio_chip_open wr_gpio_chip_close wr_gpio_line_request wr_gpio_line_get wr_gpio_line_set \
  wr_gpio_line_release
# the line layer over the installed libgpiod's own calls (1.x or 2.x)
WRAP_test_gpio_lines_v1 := gpiod_chip_open_lookup gpiod_chip_close gpiod_chip_get_line gpiod_chip_find_line \
  gpiod_line_request_input_flags gpiod_line_request_output_flags gpiod_line_get_value gpiod_line_set_value \
  gpiod_line_release
WRAP_test_gpio_lines_v2 := gpiod_chip_open gpiod_chip_close gpiod_chip_get_info gpiod_chip_info_get_label \
  gpiod_chip_info_free gpiod_chip_get_line_offset_from_name gpiod_chip_request_lines gpiod_line_request_get_value \
  gpiod_line_request_set_value gpiod_line_request_release
WRAP_test_gpio_lines := $(WRAP_test_gpio_lines_$(GPIOD_API))
WRAP_test_capture_v4l2 := open ioctl mmap munmap poll close
WRAP_test_wrist := wr_gpio_chip_open wr_gpio_chip_close wr_gpio_line_request wr_gpio_line_get wr_gpio_line_release
$(WRIST_TEST_BIN): $(BUILD)/tests/wrist/%: tests/wrist/%.c $(WRIST_OBJ) $(APP_OBJ) $(BUILD)/libhandpose.a
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $(WRIST_CFLAGS) -Iapp -Itests $< $(WRIST_OBJ) $(APP_OBJ) -o $@ \
	  $(call wrapped,$(WRAP_$*)) $(BUILD)/libhandpose.a -lcmocka $(WRIST_LIBS)

# make check: everything; make check SANITIZE=1: the C tests under ASan and
# UBSan only (a sanitized library cannot be loaded into Python). The fuzz
# targets' seeds and regressions are replayed by check-c (so plain, under
# the sanitizers and on arm64), and each target fuzzes briefly (mk/fuzz.mk).
check: deps
ifeq ($(SANITIZE),1)
	$(MAKE) --no-print-directory check-c
else
	$(MAKE) --no-print-directory check-c
	$(MAKE) --no-print-directory check-c SANITIZE=1
	$(MAKE) --no-print-directory check-fuzz
	$(MAKE) --no-print-directory check-python
	$(MAKE) --no-print-directory check-lint
	$(MAKE) --no-print-directory check-install
	$(MAKE) --no-print-directory check-cross
endif

check-c: lib $(TEST_BIN) $(PORTABLE_TESTS) $(AVX2_TESTS) $(WRIST_TEST_BIN) check-config check-symbols
	@set -e; for t in $(TEST_BIN) $(PORTABLE_TESTS) $(AVX2_TESTS) $(WRIST_TEST_BIN); do echo "== $$t"; $(RUN) $$t; done
	@$(MAKE) --no-print-directory check-fuzz-replay

# The shared library exports the public headers' HP_API symbols, no others.
check-symbols: $(BUILD)/libhandpose.so
	@sh tests/check_symbols.sh $(CROSS_COMPILE)nm $<

# Every compile-time knob out of its range refuses to compile.
check-config: $(BUILD)/libhandpose.a
	@sh tests/check_config.sh "$(CC) $(SANFLAGS)" $< "$(RUN)"

check-python: lib programs $(VENV)/.installed
	HP_LIB=$(abspath $(BUILD))/libhandpose.so HP_BUILD=$(BUILD) $(PY) -m pytest -q tests/python tests/e2e

# db_tools linted (ruff: pyflakes and pycodestyle) and type-checked (mypy),
# as pyproject.toml configures them: clean.
check-lint: $(VENV)/.installed
	$(VENV)/bin/ruff check db_tools
	$(VENV)/bin/mypy

# make install DESTDIR=... and pip install . in a fresh venv: db_tools finds
# the installed library through pkg-config and answers as the build does.
check-install: lib programs $(VENV)/.installed build/hand.hpdb
	@sh tests/check_install.sh $(BUILD) $(PY)

# The optional extras' tests (retargeting, the viewer) in their own environment;
# in make check's they skip, saying why.
check-extras: lib programs $(BUILD)/hp_dbgen $(EXTRAS_VENV)/.installed
	HP_LIB=$(abspath $(BUILD))/libhandpose.so HP_BUILD=$(BUILD) $(EXTRAS_VENV)/bin/python -m pytest -q -rs \
	  tests/python/test_retarget.py tests/python/test_viewer.py

# The board build, and its unit tests under qemu-user (arm64 code on this machine).
check-cross: deps-cross
	$(MAKE) --no-print-directory CROSS_COMPILE=aarch64-linux-gnu- all check-c
