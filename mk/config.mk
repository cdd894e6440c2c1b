# mk/config.mk - toolchain, flags and where things are built.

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
# -MMD -MP: every object and binary gets a .d file of the headers it read
ALL_CFLAGS := -std=c99 $(WARN) -ffp-contract=off -fPIC $(SANFLAGS) $(CFLAGS) -Ilib -MMD -MP
LDLIBS_M := -lm

# Cross-built test binaries run under qemu-user (without -L: with it,
# threaded programs hang).
ifeq ($(CROSS_COMPILE),aarch64-linux-gnu-)
  RUN := qemu-aarch64-static
else
  RUN :=
endif

# Libraries come through pkg-config; a cross build reads the target's .pc
# files (Debian's multiarch directory) unless $(CROSS_COMPILE)pkg-config
# exists.
TRIPLET := $(patsubst %-,%,$(CROSS_COMPILE))
ifeq ($(CROSS_COMPILE),)
  PKG_CONFIG ?= pkg-config
else ifneq ($(shell command -v $(CROSS_COMPILE)pkg-config),)
  PKG_CONFIG ?= $(CROSS_COMPILE)pkg-config
else
  PKG_CONFIG ?= PKG_CONFIG_LIBDIR=/usr/lib/$(TRIPLET)/pkgconfig:/usr/share/pkgconfig pkg-config
endif
pc = $(shell $(PKG_CONFIG) $(1) 2>/dev/null)

# What installs a job's packages, named when a build finds them missing.
ifeq ($(CROSS_COMPILE),)
  DEPS_DEMO := deps-demo
  DEPS_WRIST := deps-host
else
  DEPS_DEMO := deps-cross
  DEPS_WRIST := deps-cross
endif
# $(call need_pkgs,PACKAGES,TARGET): in a recipe, stop with the make target
# that installs them when the compiler, the C library's headers, pkg-config
# or one of PACKAGES is missing, instead of a compiler error later.
need_pkgs = $(if $(CC_OK),,$(error $(CC) cannot compile a C program here (no compiler or no C library headers): run 'make $(DEPS_DEMO)' (installs them)))$(if $(1),$(if $(shell command -v pkg-config),,$(error pkg-config is missing: run 'make $(2)' (installs it)))$(foreach p,$(1),$(if $(shell $(PKG_CONFIG) --exists $(p) 2>/dev/null && echo y),,$(error $< needs the $(p) library (pkg-config cannot find $(p).pc): run 'make $(2)' (installs it)))))
# computed once, on first use
CC_OK = $(eval CC_OK := $(shell printf '#include <string.h>\nint main(void){return 0;}\n' | $(CC) -x c -fsyntax-only - 2>/dev/null && echo y))$(CC_OK)

VENV := build/venv
EXTRAS_VENV := build/venv-extras
PY := $(VENV)/bin/python
