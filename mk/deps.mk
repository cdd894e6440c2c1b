# mk/deps.mk - what each job installs, and only that: apt packages when
# missing (sudo when not root), the Python environment in build/venv with
# db_tools installed from its pyproject.toml.
#
#   deps-demo   the demo: a C compiler, Python with db_tools' own dependencies
#   deps        everything make check needs: the wrist app's libraries, cmocka,
#               the test libraries (OpenCV, SciPy, scikit-image, ...), and
#               deps-cross (the arm64 architecture, the cross compiler, qemu),
#               deps-fuzz (clang with libFuzzer)

.PHONY: deps deps-demo deps-host deps-cross deps-venv deps-fuzz

# the demo builds the library and hp_sim (which reads INI files with inih)
APT_DEMO := gcc libc6-dev make pkg-config libinih-dev
APT_HOST := $(APT_DEMO) libcmocka-dev valgrind libgpiod-dev libusb-1.0-0-dev
APT_CROSS := gcc-aarch64-linux-gnu libc6-dev-arm64-cross \
  libcmocka-dev:arm64 libinih-dev:arm64 libgpiod-dev:arm64 libusb-1.0-0-dev:arm64 \
  qemu-user-static qemu-system-arm cpio squashfs-tools kmod \
  device-tree-compiler mtools fdisk dosfstools e2fsprogs
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

# $(call apt_install,PACKAGES): install those not installed yet
apt_install = @missing=""; for p in $(1); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "deps: installing$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

deps: deps-host deps-cross deps-venv deps-fuzz

# clang and its libFuzzer runtime (make fuzz, and its part of make check)
deps-fuzz:
	$(call apt_install,clang libclang-rt-dev)

deps-demo:
	$(call apt_install,$(APT_DEMO))
	@$(MAKE) --no-print-directory $(VENV)/.demo-installed

deps-host:
	$(call apt_install,$(APT_HOST))

deps-cross:
	@if ! dpkg --print-foreign-architectures | grep -qx arm64; then \
	  echo "deps: adding the arm64 architecture (the board's libraries)"; \
	  $(SUDO) dpkg --add-architecture arm64 && $(SUDO) apt-get update -qq; \
	fi
	$(call apt_install,$(APT_CROSS))

deps-venv: $(VENV)/.installed

$(VENV)/bin/python:
	@echo "deps: Python environment in $(VENV)"
	@command -v python3 >/dev/null || { $(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq python3 python3-venv; }
	@python3 -m venv $(VENV) || { $(SUDO) apt-get install -y -qq python3-venv && python3 -m venv $(VENV); }

# db_tools and its own runtime dependencies (pyproject.toml), editable: the demo's
$(VENV)/.demo-installed: pyproject.toml | $(VENV)/bin/python
	$(VENV)/bin/pip install -q --disable-pip-version-check -e .
	@touch $@

# and the libraries the tests check against
$(VENV)/.installed: tests/python/requirements.txt $(VENV)/.demo-installed
	$(VENV)/bin/pip install -q --disable-pip-version-check -r tests/python/requirements.txt
	@touch $@

# A second environment with the optional extras (retargeting, the viewer), so
# that make check's own never has them: what it tests works without them.
$(EXTRAS_VENV)/.installed: pyproject.toml tests/python/requirements.txt tests/python/requirements-extras.txt
	@echo "deps: Python environment with the retarget and viewer extras in $(EXTRAS_VENV)"
	@python3 -m venv $(EXTRAS_VENV)
	$(EXTRAS_VENV)/bin/pip install -q --disable-pip-version-check -e . -r tests/python/requirements.txt \
	  -r tests/python/requirements-extras.txt
	@touch $@
