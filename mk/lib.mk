# mk/lib.mk - the library: one object per lib/*.c, archived and linked.

LIB_SRC := $(wildcard lib/*.c)
LIB_OBJ := $(patsubst lib/%.c,$(BUILD)/obj/lib/%.o,$(LIB_SRC))
HEADERS := lib/handpose.h lib/hp_config.h
DEPFILES += $(LIB_OBJ:.o=.d)

.PHONY: lib
lib: $(BUILD)/libhandpose.a $(BUILD)/libhandpose.so $(BUILD)/libhandpose.pc

$(BUILD)/obj/lib/%.o: lib/%.c
	$(call need_pkgs,,)
	@mkdir -p $(@D)
	$(call say,CC,$<)
	$(Q)$(CC) $(ALL_CFLAGS) -c $< -o $@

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
