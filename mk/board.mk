# mk/board.mk - the board's firmware image and the emulated board.

CROSS_BUILD := build/aarch64-linux-gnu
IMAGE_DB ?= build/hand.hpdb
IMAGE_CONFIG ?= board/can-hand-16.ini

.PHONY: image board-test board-bench board-powercut board-soak board-test-programs

# build/image/: initramfs.cpio.gz and rootfs.squashfs, reproducible
image: deps
	$(MAKE) --no-print-directory CROSS_COMPILE=aarch64-linux-gnu- all
	@[ -f $(IMAGE_DB) ] || $(MAKE) --no-print-directory db
	sh board/mkimage.sh build/image $(CROSS_BUILD) $(IMAGE_DB) $(IMAGE_CONFIG)

# Boots the image with its test in qemu-system-aarch64 (board/board_test.py).
board-test-programs: deps lib
	$(MAKE) --no-print-directory CROSS_COMPILE=aarch64-linux-gnu- all $(CROSS_BUILD)/board/can_sniff \
	  $(CROSS_BUILD)/board/v4l2_feed $(CROSS_BUILD)/board/maestro_gadget \
	  $(patsubst build/%,$(CROSS_BUILD)/%,$(TEST_BIN) $(WRIST_TEST_BIN))

board-test: board-test-programs
	HP_LIB=$(abspath $(BUILD))/libhandpose.so $(PY) board/board_test.py --cross $(CROSS_BUILD)

# hp_wrist for MINUTES with every output live and faults every 20 s
# (board/board_soak.py).
MINUTES ?= 3
board-soak: board-test-programs
	HP_LIB=$(abspath $(BUILD))/libhandpose.so $(PY) board/board_soak.py --cross $(CROSS_BUILD) --minutes $(MINUTES)

# The session log through CUTS power cuts (board/board_powercut.py): ext4 on
# a virtio disk, the QEMU process killed at random moments, booted again.
CUTS ?= 20
board-powercut: board-test-programs
	HP_LIB=$(abspath $(BUILD))/libhandpose.so $(PY) board/board_powercut.py --cross $(CROSS_BUILD) --cuts $(CUTS)

# The emulated board's test helpers (board/test/), built for the target.
$(BUILD)/board/%: board/test/%.c
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $< -o $@

# The product's answer on the board's CPU in instructions (board/board_bench.py):
# the image with the default database in qemu -icount shift=0; bench/board.json.
board-bench: deps lib
	$(MAKE) --no-print-directory CROSS_COMPILE=aarch64-linux-gnu- all $(CROSS_BUILD)/board/v4l2_feed
	@[ -f $(IMAGE_DB) ] || $(MAKE) --no-print-directory db
	HP_LIB=$(abspath $(BUILD))/libhandpose.so HP_BUILD=$(BUILD) $(PY) board/board_bench.py --cross $(CROSS_BUILD) --db $(IMAGE_DB)
