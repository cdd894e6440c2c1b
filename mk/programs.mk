# mk/programs.mk - hp_sim and hp_wrist (app/), each source compiled once
# into an object both programs and the wrist tests link; the benchmarks.

APP_SRC := app/frame_io.c app/png.c app/db_map.c app/binarize_spec.c app/json_line.c app/ini_file.c app/profile.c \
  app/calibrate.c
APP_OBJ := $(patsubst app/%.c,$(BUILD)/obj/app/%.o,$(APP_SRC))
# The wrist app's GPIO layer for the installed libgpiod: 1.x or 2.x. The flags
# are looked up when used (deps-... may have installed the libraries since).
GPIOD_API := $(if $(filter 1.%,$(call pc,--modversion libgpiod)),v1,v2)
WRIST_SRC := $(filter-out app/wrist/gpio_lines_v%.c,$(wildcard app/wrist/*.c)) app/wrist/gpio_lines_$(GPIOD_API).c
WRIST_OBJ := $(patsubst app/%.c,$(BUILD)/obj/app/%.o,$(WRIST_SRC))
WRIST_PKGS := inih libgpiod libusb-1.0
WRIST_LIBS = $(call pc,--libs $(WRIST_PKGS)) -lpthread $(LDLIBS_M)
WRIST_CFLAGS = $(call pc,--cflags $(WRIST_PKGS))
INIH_LIBS = $(call pc,--libs inih)
BENCH_BIN := $(patsubst bench/%.c,$(BUILD)/%,$(wildcard bench/*.c))
DEPFILES += $(APP_OBJ:.o=.d) $(WRIST_OBJ:.o=.d) $(BUILD)/obj/app/hp_sim.d $(BUILD)/obj/app/hp_wrist.d $(BUILD)/obj/app/hp_calibrate.d \
  $(BENCH_BIN:=.d)

.PHONY: programs
programs: $(BUILD)/hp_sim $(BUILD)/hp_wrist $(BUILD)/hp_calibrate

$(BUILD)/obj/app/%.o: app/%.c
	$(call need_pkgs,$(if $(filter app/wrist/% app/hp_wrist.c,$<),$(WRIST_PKGS),inih),$(if $(filter app/wrist/% app/hp_wrist.c,$<),$(DEPS_WRIST),$(DEPS_DEMO)))
	@mkdir -p $(@D)
	$(call say,CC,$<)
	$(Q)$(CC) $(ALL_CFLAGS) $(WRIST_CFLAGS) -Iapp -c $< -o $@

$(BUILD)/hp_sim: $(BUILD)/obj/app/hp_sim.o $(APP_OBJ) $(BUILD)/libhandpose.a
	$(call say,LD,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $^ -o $@ $(INIH_LIBS) $(LDLIBS_M)

$(BUILD)/hp_calibrate: $(BUILD)/obj/app/hp_calibrate.o $(APP_OBJ) $(BUILD)/libhandpose.a
	$(call say,LD,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $^ -o $@ $(INIH_LIBS) $(LDLIBS_M)

$(BUILD)/hp_wrist: $(BUILD)/obj/app/hp_wrist.o $(WRIST_OBJ) $(APP_OBJ) $(BUILD)/libhandpose.a
	$(call say,LD,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $^ -o $@ $(WRIST_LIBS)

# Benchmark programs (bench/*.c), linked like the tests; hp_stages reads
# frames and the database as hp_sim does.
$(BUILD)/hp_stages: bench/hp_stages.c $(BUILD)/obj/app/frame_io.o $(BUILD)/obj/app/db_map.o \
		$(BUILD)/obj/app/profile.o $(BUILD)/obj/app/ini_file.o $(BUILD)/libhandpose.a
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -Iapp -Ibench -Itests $(filter %.c %.o %.a,$^) -o $@ $(INIH_LIBS) $(LDLIBS_M)

$(BUILD)/hp_%: bench/hp_%.c $(BUILD)/libhandpose.a
	@mkdir -p $(@D)
	$(call say,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -Itests -Ibench $< -o $@ $(BUILD)/libhandpose.a $(LDLIBS_M)
