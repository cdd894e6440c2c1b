# mk/fresh.mk - make fresh-test: the README's two commands on really fresh
# Debian systems (tests/fresh/fresh_test.sh): a minimal root of each
# release from Debian's own packages, this repository's HEAD cloned in, the
# commands run there as written. Needs root (mmdebstrap, chroot).
#
#   make fresh-test                               trixie: demo and check; bookworm: demo
#   make fresh-test FRESH_RUNS="bookworm:check"   others

FRESH_RUNS ?= trixie:demo,check bookworm:demo
FRESH_DIR := build/fresh

.PHONY: fresh-test
fresh-test:
	$(call apt_install,mmdebstrap git)
	sh tests/fresh/fresh_test.sh $(FRESH_DIR) $(FRESH_RUNS)
