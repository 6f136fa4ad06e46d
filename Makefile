# tensile-tester firmware simulator: `make` builds everything, `make test` runs
# every test, `make bench` prints the benchmarks. See README.md.
CC      ?= gcc
BUILD   := build
WARN    := -Wall -Wextra -Werror
# Includes across folders name the folder from the top ("proto/proto.h",
# "host/plant/plant.h"): the floor an include reaches is in its text, and
# tools/check_layers.sh reads it there (docs/architecture.md).
CSTD    := -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -I.
OPT     ?= -O2 -g
OPT_DEM ?= -O3 -g
DEPS    := -MMD -MP
# make SAN=1 (test, bench, ...): everything built with AddressSanitizer and
# UndefinedBehaviorSanitizer, a finding ends the program (.ci/run runs the
# tests so too). The objects know the flags they were built with
# ($(BUILD)/flags.stamp), so switching rebuilds.
ifeq ($(SAN),1)
SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
OPT      := -O1 -g
OPT_DEM  := -O1 -g
endif
LDFLAGS ?=
LDFLAGS += $(SANFLAGS)
CFLAGS_HOST := $(CSTD) $(WARN) $(OPT) $(SANFLAGS) $(DEPS)
# Firmware: integer registers only, so any float or double is a compile error
# (gcc: "SSE register return with SSE disabled"); see tools/check_firmware.sh.
CFLAGS_FW   := $(CSTD) $(WARN) $(OPT) $(SANFLAGS) $(DEPS) -mgeneral-regs-only
# The DEM core is the hot loop of a live test. Its vector paths must give the
# scalar reference's bits: no fused multiply-adds (gcc contracts a * b + c
# where it may, clang within an expression), and sqrt without errno so that
# it vectorises; -Wno-psabi: the vector helpers are inlined, no ABI crosses
# them. Its step runs on OpenMP threads (docs/dem.md).
OPENMP      ?= -fopenmp
CFLAGS_DEM  := $(CSTD) $(WARN) $(OPT_DEM) -ffp-contract=off -fno-math-errno -Wno-psabi $(OPENMP) $(SANFLAGS) $(DEPS)
LDLIBS_HOST := -lcsv -lmsgpackc -lm $(OPENMP)

# proto/proto.c (the codec) is in the firmware image and built as firmware;
# proto/proto_text.c (the table's names and units) is the host's.
PROTO_SRC := proto/proto.c
PROTO_TEXT_SRC := proto/proto_text.c
LIB_SRC  := $(wildcard lib/*.c)
FW_SRC   := $(wildcard firmware/*.c)
HAL_SRC  := $(filter-out hal/hal_sim.c,$(wildcard hal/*.c))
SIM_SRC  := $(wildcard hal/hal_sim.c)
DEM_SRC  := $(wildcard dem_core/*.c)
HOST_SRC := $(filter-out host/cli/main.c,$(wildcard host/*/*.c)) $(PROTO_TEXT_SRC)

PROTO_OBJ := $(PROTO_SRC:%.c=$(BUILD)/%.o)
LIB_OBJ  := $(LIB_SRC:%.c=$(BUILD)/%.o)
FW_OBJ   := $(FW_SRC:%.c=$(BUILD)/%.o)
HAL_OBJ  := $(HAL_SRC:%.c=$(BUILD)/%.o)
SIM_OBJ  := $(SIM_SRC:%.c=$(BUILD)/%.o)
DEM_OBJ  := $(DEM_SRC:%.c=$(BUILD)/%.o)
HOST_OBJ := $(HOST_SRC:%.c=$(BUILD)/%.o)
MOCK_OBJ := $(patsubst %.c,$(BUILD)/%.o,$(wildcard tests/mocks/*.c))

# Tests: tests/unit/ mirrors the source tree (tests/unit/firmware/test_motion.c
# tests firmware/motion.c, tests/unit/host/plant/ the plant room ...) and the
# folder is the link group: firmware/ runs the firmware against the mocked HAL
# (and proto_text.o: the failure messages of tests/analysis_ref.h name methods
# and results); dem_core/ the DEM core alone; hal/, proto/, host/*/ and
# tests/integration/ link the whole host side. The binary of tests/X/test_y.c
# is build/tests/X/test_y (tests/README.md).
UNIT_SRC   := $(sort $(wildcard tests/unit/*/test_*.c tests/unit/*/*/test_*.c))
$(if $(wildcard tests/unit/*.c),$(error tests/unit/ takes its tests in the folder of the source they test: $(wildcard tests/unit/*.c)))
FW_TESTS   := $(patsubst %.c,$(BUILD)/%,$(filter tests/unit/firmware/%,$(UNIT_SRC)))
DEM_TESTS  := $(patsubst %.c,$(BUILD)/%,$(filter tests/unit/dem_core/%,$(UNIT_SRC)))
HOST_TESTS := $(patsubst %.c,$(BUILD)/%,$(filter-out tests/unit/firmware/% tests/unit/dem_core/%,$(UNIT_SRC)))
INT_TESTS  := $(patsubst %.c,$(BUILD)/%,$(sort $(wildcard tests/integration/test_*.c)))
BENCH_BIN  := $(patsubst bench/%.c,$(BUILD)/bench/%,$(wildcard bench/*.c))

.PHONY: all test bench check-firmware clean deps run FORCE
all: $(BUILD)/tensile $(BUILD)/layers.ok

# The flags every object was built with: rewritten (and so newer than every
# object) only when they change, which rebuilds everything.
FLAGS_NOW := $(CC) | $(CFLAGS_HOST) | $(CFLAGS_FW) | $(CFLAGS_DEM) | $(LDFLAGS)
$(BUILD)/flags.stamp: FORCE
	@mkdir -p $(@D)
	@echo '$(FLAGS_NOW)' | cmp -s - $@ || echo '$(FLAGS_NOW)' >$@
FORCE:

$(BUILD)/firmware/%.o: firmware/%.c $(BUILD)/flags.stamp
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_FW) -c $< -o $@
$(PROTO_OBJ): $(BUILD)/%.o: %.c $(BUILD)/flags.stamp
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_FW) -c $< -o $@
$(BUILD)/dem_core/%.o: dem_core/%.c $(BUILD)/flags.stamp
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_DEM) -c $< -o $@
$(BUILD)/%.o: %.c $(BUILD)/flags.stamp
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) -c $< -o $@

$(BUILD)/libtensile.a: $(LIB_OBJ) $(PROTO_OBJ) $(FW_OBJ) $(HAL_OBJ) $(SIM_OBJ) $(DEM_OBJ) $(HOST_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

# The house's rules (docs/architecture.md): an include up a floor, a call into a
# folder that may not be used, or a circle of calls fails the build.
$(BUILD)/layers.ok: tools/check_layers.sh $(LIB_OBJ) $(PROTO_OBJ) $(FW_OBJ) $(HAL_OBJ) $(SIM_OBJ) $(DEM_OBJ) $(HOST_OBJ) \
                    $(BUILD)/host/cli/main.o
	@sh tools/check_layers.sh $(filter %.o,$^)
	@touch $@

$(BUILD)/tensile: $(BUILD)/host/cli/main.o $(BUILD)/libtensile.a
	$(CC) $(LDFLAGS) -o $@ $(filter %.c %.o %.a,$^) $(LDLIBS_HOST)

$(FW_TESTS): $(BUILD)/%: %.c $(PROTO_OBJ) $(PROTO_TEXT_SRC:%.c=$(BUILD)/%.o) $(FW_OBJ) $(MOCK_OBJ) $(HAL_OBJ)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) $(LDFLAGS) -o $@ $(filter %.c %.o %.a,$^) -lcmocka -lmsgpackc -lm
$(DEM_TESTS): $(BUILD)/%: %.c $(DEM_OBJ) $(LIB_OBJ)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) $(LDFLAGS) -o $@ $(filter %.c %.o %.a,$^) -lcmocka -lm $(OPENMP)
$(HOST_TESTS): $(BUILD)/%: %.c $(BUILD)/libtensile.a
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) $(LDFLAGS) -o $@ $(filter %.c %.o %.a,$^) -lcmocka $(LDLIBS_HOST)
$(INT_TESTS): $(BUILD)/%: %.c $(BUILD)/libtensile.a
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) $(LDFLAGS) -o $@ $(filter %.c %.o %.a,$^) -lcmocka $(LDLIBS_HOST)
$(BENCH_BIN): $(BUILD)/bench/%: bench/%.c $(BUILD)/libtensile.a
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) $(LDFLAGS) -o $@ $(filter %.c %.o %.a,$^) $(LDLIBS_HOST)

# The soak (make soak, not in make test): tests/soak/, tools/soak.sh.
SOAK_BIN := $(BUILD)/tests/soak/soak_run
$(SOAK_BIN): $(BUILD)/%: %.c $(BUILD)/libtensile.a
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) $(LDFLAGS) -o $@ $(filter %.c %.o %.a,$^) $(LDLIBS_HOST)
.PHONY: soak
soak: deps all $(SOAK_BIN)
	@tools/soak.sh

# Fuzzing (fuzz/, clang's libFuzzer with ASan and UBSan): make fuzz runs each
# target for FUZZ_SECONDS (or FUZZ_RUNS inputs) from its committed corpus
# (fuzz/corpus/NAME), new inputs kept in $(BUILD)/fuzz/corpus-NAME.
FUZZ_CC      ?= clang
FUZZ_FLAGS   := $(CSTD) -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
FUZZ_SECONDS ?= 60
FUZZ_BIN     := $(patsubst fuzz/%.c,$(BUILD)/fuzz/%,$(wildcard fuzz/fuzz_*.c))
$(BUILD)/fuzz/fuzz_udp: fuzz/fuzz_udp.c hal/can_udp.c
$(BUILD)/fuzz/fuzz_csv: fuzz/fuzz_csv.c host/specimen/csv_curve.c host/common/csvio.c
$(BUILD)/fuzz/fuzz_proto: fuzz/fuzz_proto.c $(PROTO_SRC)
$(BUILD)/fuzz/fuzz_controller: fuzz/fuzz_controller.c $(PROTO_SRC) $(FW_SRC)
$(BUILD)/fuzz/fuzz_slcan: fuzz/fuzz_slcan.c hal/slcan.c
$(BUILD)/fuzz/fuzz_plan: fuzz/fuzz_plan.c host/series/plan.c host/common/settings.c host/common/hparams.c \
    host/common/od.c dem_core/dumbbell.c $(filter-out firmware/controller.c,$(FW_SRC)) $(PROTO_SRC)
$(BUILD)/fuzz/fuzz_material: fuzz/fuzz_material.c host/specimen/specimen_material.c host/common/csvio.c \
    host/common/hparams.c
$(BUILD)/fuzz/fuzz_method: fuzz/fuzz_method.c host/common/method.c host/common/settings.c host/common/hparams.c \
    host/common/od.c dem_core/dumbbell.c $(filter-out firmware/controller.c,$(FW_SRC)) $(PROTO_SRC)
$(filter-out $(BUILD)/fuzz/fuzz_cli,$(FUZZ_BIN)):
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_FLAGS) -o $@ $(filter %.c,$^) -lmsgpackc -lcsv -lm
# fuzz_cli: the real `tensile` (main renamed tensile_main) on the whole host
# side, its objects built once each in $(BUILD)/fuzz/obj/ (instrumented, no
# OpenMP); the linker's --wrap puts the stops where parsing ends (fuzz_cli.c).
FUZZ_OBJ_FLAGS := $(CSTD) -g -O1 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all $(DEPS)
FUZZ_CLI_OBJ   := $(patsubst %.c,$(BUILD)/fuzz/obj/%.o,$(LIB_SRC) $(PROTO_SRC) $(FW_SRC) $(HAL_SRC) $(SIM_SRC) \
                    $(DEM_SRC) $(HOST_SRC) host/cli/main.c)
FUZZ_CLI_WRAP  := cli_parse_number cli_test_option cli_out_dir cli_catch_stop_signals paced_pin_cpu \
                  run_open run_specimen_create can_open outfile_open runner_run series_dir_prepare collect_read
$(BUILD)/fuzz/obj/%.o: %.c
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_OBJ_FLAGS) -c $< -o $@
$(BUILD)/fuzz/obj/host/cli/main.o: FUZZ_OBJ_FLAGS += -Dmain=tensile_main
# The DEM core's CPU dispatch is gcc's (clang 14 lacks "x86-64-v3"); never run here.
$(BUILD)/fuzz/obj/dem_core/%.o: dem_core/%.c
	@mkdir -p $(@D)
	$(CC) $(CSTD) -g -O1 -Wno-psabi $(DEPS) -c $< -o $@
$(BUILD)/fuzz/fuzz_cli: fuzz/fuzz_cli.c $(FUZZ_CLI_OBJ)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_FLAGS) -o $@ $< $(FUZZ_CLI_OBJ) $(FUZZ_CLI_WRAP:%=-Wl,--wrap=%) -lmsgpackc -lcsv -lm
.PHONY: fuzz
fuzz: $(FUZZ_BIN)
	@tools/fuzz.sh $(FUZZ_BIN)

# Install the Debian packages the build and the tests need (root; no-op when present).
deps:
	@tools/deps.sh

test: deps all $(FW_TESTS) $(DEM_TESTS) $(HOST_TESTS) $(INT_TESTS)
	@tools/run_tests.sh $(FW_TESTS) $(DEM_TESTS) $(HOST_TESTS) $(INT_TESTS)

check-firmware: $(PROTO_OBJ) $(FW_OBJ)
	@tools/check_firmware.sh $(PROTO_OBJ) $(FW_OBJ)

bench: deps all $(BENCH_BIN)
	@tools/bench.sh $(BENCH_BIN)

run: deps all
	$(BUILD)/tensile run --out out

clean:
	rm -rf $(BUILD)

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)

# The aarch64 cross build (make cross-aarch64), run under qemu by tests/cross/.
include tools/cross.mk

# The firmware on a Cortex-M3 board under qemu (make firmware-arm; docs/mcu.md).
include tools/mcu.mk
