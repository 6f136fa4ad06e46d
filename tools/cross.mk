# tools/cross.mk - the aarch64 cross build, included from the Makefile.
#   make cross-aarch64   builds build-aarch64/tensile and the DEM unit tests
#                        (the Makefile's DEM_TESTS, tests/unit/dem_core/, in
#                        build-aarch64/tests/unit/dem_core/) for 64-bit Arm Linux;
# tests/cross/test_aarch64_qemu.sh runs them under qemu-aarch64 (make test).
#
# The flags are the native build's own variables (CFLAGS_DEM, CFLAGS_HOST,
# CFLAGS_FW, LDLIBS_HOST), less any x86 target option (XFLAGS_DROP), so that
# the aarch64 objects are what the same Makefile makes on an arm64 machine.
# A -fopenmp in them is passed to the links too (the cross libgomp comes with
# gcc-aarch64-linux-gnu, libgomp1:arm64 runs it).
#
# Libraries: Debian's arm64 runtime packages through multiarch (libcmocka0,
# libcsv3, libmsgpackc2, libgomp1 :arm64, installed by tools/deps.sh with
# TENSILE_DEPS=all) in /usr/lib/aarch64-linux-gnu, and the headers of the native
# -dev packages: those are Multi-Arch: same, so dpkg keeps their headers
# identical on every architecture. The arm64 -dev packages are not needed:
# libmsgpack-dev:arm64 alone would pull boost and libstdc++-dev for arm64.
# The link names (libcmocka.so ...) are symlinks made in build-aarch64/lib.
XCROSS    ?= aarch64-linux-gnu-
XCC       := $(XCROSS)gcc
XBUILD    := build-aarch64
XLIBDIR   ?= /usr/lib/aarch64-linux-gnu
XSONAMES  := libcmocka.so.0 libcsv.so.3 libmsgpackc.so.2
XFLAGS_DROP := -fsanitize=% -fno-sanitize-recover=% -march=% -mtune=% -mavx% -msse% -mfma% -mbmi% -mlzcnt -mpopcnt -mprefer-vector-width=%
xflags     = $(filter-out $(XFLAGS_DROP),$(1))
XOMP      := $(filter -fopenmp,$(CFLAGS_DEM) $(CFLAGS_HOST) $(LDFLAGS))

X_DEM_OBJ  := $(DEM_SRC:%.c=$(XBUILD)/%.o) $(LIB_SRC:%.c=$(XBUILD)/%.o)
X_OBJ      := $(PROTO_SRC:%.c=$(XBUILD)/%.o) $(FW_SRC:%.c=$(XBUILD)/%.o) $(HAL_SRC:%.c=$(XBUILD)/%.o) \
              $(SIM_SRC:%.c=$(XBUILD)/%.o) $(X_DEM_OBJ) $(HOST_SRC:%.c=$(XBUILD)/%.o)
X_DEM_TESTS := $(DEM_TESTS:$(BUILD)/%=$(XBUILD)/%)
X_LINKS    := $(XSONAMES:%=$(XBUILD)/lib/%)

.PHONY: cross-aarch64 cross-aarch64-clean
cross-aarch64: $(XBUILD)/tensile $(X_DEM_TESTS)

$(XBUILD)/firmware/%.o: firmware/%.c
	@mkdir -p $(@D)
	$(XCC) $(call xflags,$(CFLAGS_FW)) -c $< -o $@
$(PROTO_SRC:%.c=$(XBUILD)/%.o): $(XBUILD)/%.o: %.c
	@mkdir -p $(@D)
	$(XCC) $(call xflags,$(CFLAGS_FW)) -c $< -o $@
$(XBUILD)/dem_core/%.o: dem_core/%.c
	@mkdir -p $(@D)
	$(XCC) $(call xflags,$(CFLAGS_DEM)) -c $< -o $@
$(XBUILD)/%.o: %.c
	@mkdir -p $(@D)
	$(XCC) $(call xflags,$(CFLAGS_HOST)) -c $< -o $@

# libfoo.so.N -> libfoo.so, so that the native -lfoo options link here too.
$(X_LINKS): $(XBUILD)/lib/%:
	@mkdir -p $(@D)
	@test -e $(XLIBDIR)/$* || { echo "cross-aarch64: $(XLIBDIR)/$* missing (TENSILE_DEPS=all tools/deps.sh)"; exit 1; }
	ln -sf $(XLIBDIR)/$* $@ && ln -sf $(XLIBDIR)/$* $(basename $@)

$(XBUILD)/libtensile.a: $(X_OBJ)
	rm -f $@ && $(XCROSS)ar rcs $@ $^
$(XBUILD)/tensile: $(XBUILD)/host/cli/main.o $(XBUILD)/libtensile.a | $(X_LINKS)
	$(XCC) $(XOMP) -o $@ $^ -L$(XBUILD)/lib $(LDLIBS_HOST)
$(X_DEM_TESTS): $(XBUILD)/%: %.c $(X_DEM_OBJ) | $(X_LINKS)
	@mkdir -p $(@D)
	$(XCC) $(call xflags,$(CFLAGS_HOST)) $(XOMP) -o $@ $(filter %.c %.o,$^) -L$(XBUILD)/lib -lcmocka -lm

cross-aarch64-clean:
	rm -rf $(XBUILD)
clean: cross-aarch64-clean

-include $(shell find $(XBUILD) -name '*.d' 2>/dev/null)
