# libhandpose - top-level GNU Makefile: the table of contents.
#
#   make                 library (static, shared, pkg-config file) and programs
#   make demo            the main job: database, a held-out hand, hp_sim, the accuracy (mk/python.mk)
#   make check           every test: C unit tests (plain and ASan/UBSan), Python cross-checks, cross build
#   make check SANITIZE=1  the C tests under ASan + UBSan
#   make fuzz FUZZ_SECONDS=N   every fuzz target under libFuzzer for N seconds
#   make bench           speed figures against OpenCV/numpy/scikit-image/faiss
#   make db              build/hand.hpdb, the default database
#   make install PREFIX=/usr/local DESTDIR=   library, headers, programs, database, docs
#   make CROSS_COMPILE=aarch64-linux-gnu-   the same for the board, in build/aarch64-linux-gnu
#   make image / board-test   the board's firmware image; booted in qemu-system-aarch64
#   make fresh-test      make demo and make check on fresh Debian 13 and 12 roots (mmdebstrap)
#   make deps            install what the above need (apt packages, build/venv)

.DEFAULT_GOAL := all

include mk/config.mk     # toolchain, flags, build directories
include mk/lib.mk        # lib/: libhandpose.a, .so, .pc
include mk/programs.mk   # app/: hp_sim, hp_wrist; bench/ programs
include mk/tests.mk      # make check and its parts
include mk/fuzz.mk       # make fuzz, and the fuzz targets' part of make check
include mk/deps.mk       # apt packages and the Python environment, per job
include mk/python.mk     # db_tools: the database, the demo, benchmarks
include mk/board.mk      # the firmware image and the emulated board
include mk/install.mk    # make install
include mk/fresh.mk      # make fresh-test: the two commands on fresh Debian roots

.PHONY: all clean
all: lib programs $(BENCH_BIN)

clean:
	rm -rf $(filter-out build/venv build/venv-extras,$(wildcard build/*))

# header dependencies written by the compiler (-MMD)
-include $(DEPFILES)
