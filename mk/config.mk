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

VENV := build/venv
EXTRAS_VENV := build/venv-extras
PY := $(VENV)/bin/python
