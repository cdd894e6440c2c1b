# mk/install.mk - make install PREFIX=/usr/local DESTDIR=: the library
# (static, shared with its soname links, pkg-config file), its headers, the
# programs, the default database (when built: make db) and the docs.

DOCDIR = $(PREFIX)/share/doc/libhandpose
DATADIR = $(PREFIX)/share/handpose

.PHONY: install
install: lib programs
	install -d $(DESTDIR)$(PREFIX)/lib $(DESTDIR)$(PREFIX)/include $(DESTDIR)$(PREFIX)/lib/pkgconfig \
	  $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(DATADIR) $(DESTDIR)$(DOCDIR)
	install -m 644 $(BUILD)/libhandpose.a $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(BUILD)/libhandpose.so $(DESTDIR)$(PREFIX)/lib/libhandpose.so.$(VERSION)
	ln -sf libhandpose.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/libhandpose.so.0
	ln -sf libhandpose.so.0 $(DESTDIR)$(PREFIX)/lib/libhandpose.so
	install -m 644 $(HEADERS) $(DESTDIR)$(PREFIX)/include/
	$(call pc_lines,$(PREFIX)) > $(DESTDIR)$(PREFIX)/lib/pkgconfig/libhandpose.pc
	install -m 755 $(BUILD)/hp_sim $(BUILD)/hp_wrist $(BUILD)/hp_calibrate $(DESTDIR)$(PREFIX)/bin/
	@if [ -f $(DB) ]; then install -m 644 $(DB) $(DESTDIR)$(DATADIR)/hand.hpdb; \
	else echo "install: no $(DB) (make db builds it): $(DATADIR)/hand.hpdb not installed"; fi
	install -m 644 README.md LICENSE $(wildcard docs/*.md) docs/handpose.dbc $(DESTDIR)$(DOCDIR)/
