# mk/board.mk - the board's firmware image and the emulated board.

CROSS_BUILD := build/aarch64-linux-gnu
IMAGE_DB ?= build/hand.hpdb
# BOARD: virt (QEMU's generic machine: an initramfs and a squashfs) or
# rpi-zero2w (an SD card image for the Raspberry Pi Zero 2 W, docs/board.md)
BOARD ?= virt
ifeq ($(BOARD),rpi-zero2w)
IMAGE_CONFIG ?= board/rpi-zero2w.ini
else ifeq ($(BOARD),virt)
IMAGE_CONFIG ?= board/can-hand-16.ini
else
$(error BOARD=$(BOARD): virt or rpi-zero2w)
endif

.PHONY: image board-test board-bench board-powercut board-soak board-test-programs

# build/image/: initramfs.cpio.gz and rootfs.squashfs (virt), or
# rpi-zero2w.img (BOARD=rpi-zero2w); reproducible
image: deps
	$(MAKE) --no-print-directory CROSS_COMPILE=aarch64-linux-gnu- all
	@[ -f $(IMAGE_DB) ] || $(MAKE) --no-print-directory db
ifeq ($(BOARD),rpi-zero2w)
	HP_LIB=$(abspath $(BUILD))/libhandpose.so $(PY) board/rpi_image.py --cross $(CROSS_BUILD) --db $(IMAGE_DB) \
	  --config $(IMAGE_CONFIG) --out build/image/rpi-zero2w.img
else
	sh board/mkimage.sh build/image $(CROSS_BUILD) $(IMAGE_DB) $(IMAGE_CONFIG)
endif

# Boots the image with its test in qemu-system-aarch64 (board/board_test.py).
board-test-programs: deps lib
	$(MAKE) --no-print-directory CROSS_COMPILE=aarch64-linux-gnu- all $(CROSS_BUILD)/board/can_sniff \
	  $(CROSS_BUILD)/board/v4l2_feed $(CROSS_BUILD)/board/maestro_gadget $(CROSS_BUILD)/board/dxl_gadget \
	  $(patsubst build/%,$(CROSS_BUILD)/%,$(TEST_BIN) $(WRIST_TEST_BIN))

ifeq ($(BOARD),rpi-zero2w)
board-test: board-test-programs
	@[ -f $(IMAGE_DB) ] || $(MAKE) --no-print-directory db
	HP_LIB=$(abspath $(BUILD))/libhandpose.so $(PY) board/board_test_rpi.py --cross $(CROSS_BUILD) --db $(IMAGE_DB)
else
board-test: board-test-programs
	HP_LIB=$(abspath $(BUILD))/libhandpose.so $(PY) board/board_test.py --cross $(CROSS_BUILD)
endif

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

# the Dynamixel chain speaks the protocol through hp_wrist's own packet code
$(BUILD)/board/dxl_gadget: board/test/dxl_gadget.c app/wrist/dxl_proto.c
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -Iapp $^ -o $@

# The product's answer on the board's CPU in instructions (board/board_bench.py):
# the image with the default database in qemu -icount shift=0; bench/board.json.
board-bench: deps lib
	$(MAKE) --no-print-directory CROSS_COMPILE=aarch64-linux-gnu- all $(CROSS_BUILD)/board/v4l2_feed
	@[ -f $(IMAGE_DB) ] || $(MAKE) --no-print-directory db
	HP_LIB=$(abspath $(BUILD))/libhandpose.so HP_BUILD=$(BUILD) $(PY) board/board_bench.py --cross $(CROSS_BUILD) --db $(IMAGE_DB)
