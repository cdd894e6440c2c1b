# mk/fuzz.mk - the fuzz targets (tests/fuzz/, docs/robustness.md).
#
#   make fuzz [FUZZ_SECONDS=60] [FUZZ_TARGETS="db_open chain"]
#       each target under libFuzzer (clang, -fsanitize=fuzzer,address,undefined)
#       for FUZZ_SECONDS, from the committed seeds (tests/fuzz/corpus/T) and
#       what earlier runs found (build/fuzz/corpus/T); a crash stops it and
#       leaves its input in build/fuzz/crashes/: copy it to tests/fuzz/regress/T/
#       and it is replayed by make check from then on.
#   make check runs every target's seeds and regressions through the same
#   entry point without libFuzzer (replay.c; plain and under ASan + UBSan),
#   and each target under libFuzzer for FUZZ_CHECK_SECONDS.

FUZZ_ALL := db_open chain frame_read config profile session_log
FUZZ_TARGETS ?= $(FUZZ_ALL)
FUZZ_SECONDS ?= 60
FUZZ_CHECK_SECONDS ?= 4
FUZZ_CC ?= clang
FUZZ_REPLAY := $(patsubst %,$(BUILD)/fuzz/fuzz_%,$(FUZZ_ALL))
DEPFILES += $(FUZZ_REPLAY:=.d)

.PHONY: fuzz check-fuzz-replay check-fuzz

# The replay build: the target, replay.c's main, the programs' objects.
$(BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c $(WRIST_OBJ) $(APP_OBJ) $(BUILD)/libhandpose.a
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $(WRIST_CFLAGS) -Iapp -Itests $< tests/fuzz/replay.c $(WRIST_OBJ) $(APP_OBJ) -o $@ \
	  $(BUILD)/libhandpose.a $(WRIST_LIBS)

check-fuzz-replay: $(FUZZ_REPLAY)
	@set -e; for t in $(FUZZ_ALL); do \
	  dirs="tests/fuzz/corpus/$$t"; [ -d tests/fuzz/regress/$$t ] && dirs="$$dirs tests/fuzz/regress/$$t"; \
	  printf '== fuzz replay %-12s ' $$t; $(RUN) $(BUILD)/fuzz/fuzz_$$t $$dirs; done

# The libFuzzer build: every source once with clang's coverage and
# sanitizers, then one binary per target.
FUZZ_DIR := build/fuzz-clang
FUZZ_CFLAGS := -std=c99 $(WARN) -O1 -g -fno-omit-frame-pointer -DHP_CONFIG_NO_TARGET_CLONES \
  -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -Ilib -Iapp -Itests \
  $(WRIST_CFLAGS) -MMD -MP
FUZZ_SRC := $(LIB_SRC) $(APP_SRC) $(WRIST_SRC)
FUZZ_OBJ := $(patsubst %.c,$(FUZZ_DIR)/obj/%.o,$(FUZZ_SRC))
FUZZ_BIN := $(patsubst %,$(FUZZ_DIR)/fuzz_%,$(FUZZ_ALL))
DEPFILES += $(FUZZ_OBJ:.o=.d) $(FUZZ_BIN:=.d)

.SECONDARY: $(FUZZ_OBJ)

$(FUZZ_DIR)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(call say,CLANG,$<)
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) -c $< -o $@

$(FUZZ_DIR)/fuzz_%: tests/fuzz/fuzz_%.c $(FUZZ_OBJ)
	$(call say,CLANG,$@)
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer $< $(FUZZ_OBJ) -o $@ $(WRIST_LIBS)

# $(call fuzz_run,TARGET,SECONDS)
fuzz_run = mkdir -p build/fuzz/corpus/$(1) build/fuzz/crashes && \
  $(FUZZ_DIR)/fuzz_$(1) build/fuzz/corpus/$(1) tests/fuzz/corpus/$(1) -max_total_time=$(2) -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 $(if $(wildcard tests/fuzz/dict/$(1).dict),-dict=tests/fuzz/dict/$(1).dict) \
    -artifact_prefix=build/fuzz/crashes/$(1)- 2> build/fuzz/$(1).log || \
  { tail -n 40 build/fuzz/$(1).log; echo "fuzz $(1): a crash, kept in build/fuzz/crashes/ (copy it to tests/fuzz/regress/$(1)/)"; exit 1; }; \
  grep -h "stat::number_of_executed_units\|cov:" build/fuzz/$(1).log | tail -n 2 | tr '\n' ' '; echo

fuzz: deps-fuzz $(patsubst %,$(FUZZ_DIR)/fuzz_%,$(FUZZ_TARGETS))
	@set -e; $(foreach t,$(FUZZ_TARGETS),printf '== fuzz %-12s %s s: ' $(t) $(FUZZ_SECONDS); $(call fuzz_run,$(t),$(FUZZ_SECONDS));)

check-fuzz: deps-fuzz $(FUZZ_BIN)
	@set -e; $(foreach t,$(FUZZ_ALL),printf '== fuzz %-12s %s s: ' $(t) $(FUZZ_CHECK_SECONDS); $(call fuzz_run,$(t),$(FUZZ_CHECK_SECONDS));)

# make coverage: line and branch coverage of lib/ and app/ (gcov) over make
# check's C tests, the fuzz corpora (the seeds, regressions and what make
# fuzz found), and the Python and end-to-end tests run on the coverage
# build's library and programs; build/coverage/coverage.md.
COV := build/coverage
.PHONY: coverage
coverage: deps
	rm -rf $(COV)
	$(MAKE) --no-print-directory BUILD=$(COV) CFLAGS="-O0 -g --coverage" all check-c
	@[ -f build/hand.hpdb ] || $(MAKE) --no-print-directory db
	ln -sf $(abspath build/hand.hpdb) $(COV)/hand.hpdb
	@set -e; for t in $(FUZZ_ALL); do [ -d build/fuzz/corpus/$$t ] && $(COV)/fuzz/fuzz_$$t build/fuzz/corpus/$$t || true; done
	HP_LIB=$(abspath $(COV))/libhandpose.so HP_BUILD=$(COV) $(PY) -m pytest -q tests/python tests/e2e
	$(PY) tests/coverage_report.py --build $(COV)
