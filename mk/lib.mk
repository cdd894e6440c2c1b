# mk/lib.mk - the library: one object per lib/*.c, archived and linked.

LIB_SRC := $(wildcard lib/*.c)
LIB_OBJ := $(patsubst lib/%.c,$(BUILD)/obj/lib/%.o,$(LIB_SRC))
# The installed hp_config.h is generated: the values this library was
# built with (CFLAGS' -D overrides included), not the source's defaults.
HEADERS := lib/handpose.h lib/handpose_stages.h $(BUILD)/include/hp_config.h
DEPFILES += $(LIB_OBJ:.o=.d)

.PHONY: lib
lib: $(BUILD)/libhandpose.a $(BUILD)/libhandpose.so $(BUILD)/libhandpose.pc $(BUILD)/include/hp_config.h

$(BUILD)/include/hp_config.h: lib/hp_config.h $(LIB_OBJ)
	@mkdir -p $(@D)
	$(call say,GEN,$@)
	$(Q){ printf '%s\n' '/* hp_config.h - the compile-time values this libhandpose was built with' \
	  ' * (generated from lib/hp_config.h; docs: that file). A program must use' \
	  ' * the same: hp_config_check(HP_CONFIG_SIGNATURE) refuses other values. */' \
	  '#ifndef HP_CONFIG_H' '#define HP_CONFIG_H' ''; \
	  $(CC) $(filter-out -MMD -MP,$(ALL_CFLAGS)) -dM -E -x c lib/hp_config.h | grep '^#define HP_CONFIG_' | \
	  grep -v '^#define HP_CONFIG_H ' | LC_ALL=C sort; printf '%s\n' '' '#endif /* HP_CONFIG_H */'; } > $@.tmp
	$(Q)mv $@.tmp $@

$(BUILD)/obj/lib/%.o: lib/%.c
	$(call need_pkgs,,)
	@mkdir -p $(@D)
	$(call say,CC,$<)
	$(Q)$(CC) $(ALL_CFLAGS) -fvisibility=hidden -c $< -o $@

$(BUILD)/libhandpose.a: $(LIB_OBJ)
	@rm -f $@
	$(call say,AR,$@)
	$(Q)$(AR) rcs $@ $^

$(BUILD)/libhandpose.so: $(LIB_OBJ)
	$(call say,LD,$@)
	$(Q)$(CC) $(ALL_CFLAGS) -shared -Wl,-soname,libhandpose.so.0 -o $@ $^ $(LDLIBS_M)

# pkg-config file for a prefix: $(call pc_lines,PREFIX)
pc_lines = printf '%s\n' 'prefix=$(1)' 'libdir=$${prefix}/lib' 'includedir=$${prefix}/include' '' \
	  'Name: libhandpose' 'Description: Hand pose features from a back-of-hand camera' \
	  'Version: $(VERSION)' 'Libs: -L$${libdir} -lhandpose' 'Libs.private: -lm' \
	  'Cflags: -I$${includedir}'

$(BUILD)/libhandpose.pc: mk/lib.mk
	@mkdir -p $(@D)
	@$(call pc_lines,$(PREFIX)) > $@
