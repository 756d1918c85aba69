# skeltrack - one entry point.
#   make            build/skeltrack and build/libskeltrack_core.a
#   make test       every CMocka test (installs libcmocka-dev when missing and root)
#   make check      the gates of STYLE.md: -Werror, cppcheck MISRA, clang-tidy,
#                   stack usage bound, nm heap/stdio check, tests under ASan+UBSan
#   make demo       the main job on an embedded default (arrives with tracking)

CC      ?= cc
BUILD   ?= build
DATA    ?= ../shared/data

STD      = -std=c99
WARN     = -Wall -Wextra -Wpedantic -Wdouble-promotion -Wconversion -Wshadow \
           -Wfloat-equal -Wcast-align -Wvla -Wundef -Wstrict-prototypes \
           -Wmissing-prototypes
# sim/ and tests/ are host tooling: warnings on, but not the strict core set.
HOSTWARN = -Wall -Wextra -Wno-unused-parameter
OPT     ?= -O2
FPFLAGS  = -ffp-contract=off -fno-fast-math
CPPFLAGS_CORE = -Icore/include
CFLAGS_CORE   = $(STD) $(WARN) $(OPT) $(FPFLAGS) -fstack-usage $(EXTRA_CFLAGS)
CFLAGS_HOST   = -std=c99 -D_POSIX_C_SOURCE=200809L $(HOSTWARN) $(OPT) $(FPFLAGS) $(EXTRA_CFLAGS)
LDLIBS_HOST   = -lm -lpthread -Wl,-z,now

CORE_SRC  := $(wildcard core/src/*.c)
CORE_OBJ  := $(patsubst core/src/%.c,$(BUILD)/core/%.o,$(CORE_SRC))
CORE_LIB  := $(BUILD)/libskeltrack_core.a

PORT_SRC  := $(wildcard port/*.c) $(wildcard port/host/*.c)
PORT_OBJ  := $(patsubst %.c,$(BUILD)/%.o,$(PORT_SRC))

SIM_SRC   := $(filter-out sim/main.c,$(wildcard sim/*.c))
SIM_OBJ   := $(patsubst %.c,$(BUILD)/%.o,$(SIM_SRC))
SIM_LIB   := $(BUILD)/libskeltrack_sim.a

UNIT_SRC  := $(wildcard tests/unit/test_*.c)
INTEG_SRC := $(wildcard tests/integration/test_*.c)
SUPPORT_SRC := $(wildcard tests/support/*.c)
SUPPORT_OBJ := $(patsubst %.c,$(BUILD)/%.o,$(SUPPORT_SRC))
TEST_BIN  := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(UNIT_SRC)) \
             $(patsubst tests/integration/%.c,$(BUILD)/tests/%,$(INTEG_SRC))

.PHONY: all test check demo clean cmocka tests-build bench eval
all: $(BUILD)/skeltrack $(CORE_LIB)

$(BUILD)/core/%.o: core/src/%.c $(wildcard core/include/skeltrack/*.h core/src/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) $(CFLAGS_CORE) -c $< -o $@

$(CORE_LIB): $(CORE_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/port/%.o: port/%.c $(wildcard port/*.h port/host/*.h core/include/skeltrack/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Iport $(CFLAGS_CORE) -D_POSIX_C_SOURCE=200809L -c $< -o $@

$(BUILD)/sim/%.o: sim/%.c $(wildcard sim/*.h core/include/skeltrack/*.h port/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Iport -Isim $(CFLAGS_HOST) -c $< -o $@

$(SIM_LIB): $(SIM_OBJ) $(PORT_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/skeltrack: $(BUILD)/sim/main.o $(SIM_LIB) $(CORE_LIB)
	$(CC) $(CFLAGS_HOST) -o $@ $^ $(LDLIBS_HOST)

# ---- tests ---------------------------------------------------------------
CMOCKA_CFLAGS := $(shell pkg-config --cflags cmocka 2>/dev/null)
CMOCKA_LIBS   := $(shell pkg-config --libs cmocka 2>/dev/null || echo -lcmocka)

$(BUILD)/tests/support/%.o: tests/support/%.c $(wildcard tests/support/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Iport -Isim -Itests/support $(CFLAGS_HOST) $(CMOCKA_CFLAGS) -c $< -o $@

# unit tests of core modules link the core alone
$(BUILD)/tests/test_%: tests/unit/test_%.c $(SUPPORT_OBJ) $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Itests/support $(CFLAGS_HOST) $(CMOCKA_CFLAGS) -o $@ $< $(SUPPORT_OBJ) $(CORE_LIB) $(CMOCKA_LIBS) $(LDLIBS_HOST)

$(BUILD)/tests/test_%: tests/integration/test_%.c $(SUPPORT_OBJ) $(SIM_LIB) $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Iport -Isim -Itests/support $(CFLAGS_HOST) $(CMOCKA_CFLAGS) -o $@ $< $(SUPPORT_OBJ) $(SIM_LIB) $(CORE_LIB) $(CMOCKA_LIBS) $(LDLIBS_HOST)

cmocka:
	@sh tools/ensure_cmocka.sh

tests-build: cmocka
	@$(MAKE) --no-print-directory all $(TEST_BIN)

test: tests-build
	@SKELTRACK_DATA=$(DATA) BUILD=$(BUILD) sh tools/run_tests.sh $(TEST_BIN)

# CHECK_GATES: run only these gates, e.g. make check CHECK_GATES="misra nm"
check: cmocka
	@BUILD="$(BUILD)" CC="$(CC)" DATA="$(DATA)" MAKE="$(MAKE)" bash tools/check.sh $(CHECK_GATES)

demo: all posedb
	@BUILD=$(BUILD) sh tools/demo.sh

eval: all posedb
	@BUILD=$(BUILD) SKELTRACK_DATA=$(DATA) sh tools/eval.sh

bench: all
	@BUILD=$(BUILD) sh tools/bench.sh

# ---- pose databases (docs/posedb.md): the defaults of --init posedb ---------
#   make posedb     $(BUILD)/posedb/human.skdb and sheep.skdb (synthetic motion,
#                   plus the BVH capture of $(DATA) for the human when present)
POSEDB_DIR   = $(BUILD)/posedb
POSEDB_THIN ?= 4
POSEDB_BVH   = $(wildcard $(DATA)/bvh/*.bvh)
.PHONY: posedb
posedb: $(POSEDB_DIR)/human.skdb $(POSEDB_DIR)/sheep.skdb

$(POSEDB_DIR)/human.skdb: $(BUILD)/skeltrack
	@mkdir -p $(dir $@)
	$(BUILD)/skeltrack posedb build --model human --thin $(POSEDB_THIN) --seeds 601-604 --seconds 30 \
	    --from-synth tpose,apose,stand,walk,sit,jump,arms,mixed $(foreach f,$(POSEDB_BVH),--from-bvh $(f)) \
	    --out $@ --quiet

$(POSEDB_DIR)/sheep.skdb: $(BUILD)/skeltrack
	@mkdir -p $(dir $@)
	$(BUILD)/skeltrack posedb build --model sheep --thin $(POSEDB_THIN) --seeds 601-602 --seconds 30 \
	    --from-synth stand,walk,trot,turn,graze,headup,headshake,stopstart,mixed --out $@ --quiet

# ---- pose databases of make bench (tools/bench.sh times the start with each) ---
#   make bench-posedb   $(BUILD)/bench/posedb_{10k,34k,168k}.skdb: synthetic human
#                       motion only (no BVH, no thinning), so each build is
#                       deterministic and its size exact; the commands of
#                       docs/posedb.md section 6. Rebuilt only with the binary;
#                       each $@.txt records the command and its build time.
BENCH_PDB_DIR       = $(BUILD)/bench
BENCH_PDB           = $(BENCH_PDB_DIR)/posedb_10k.skdb $(BENCH_PDB_DIR)/posedb_34k.skdb \
                      $(BENCH_PDB_DIR)/posedb_168k.skdb
BENCH_PDB_ARGS_10k  = --from-synth walk,arms,sit,jump --seeds 601 --seconds 25
BENCH_PDB_ARGS_34k  = --from-synth walk,arms,sit,jump --seeds 601-603 --seconds 28.5
BENCH_PDB_ARGS_168k = --from-synth tpose,apose,stand,walk,sit,jump,arms,mixed --seeds 601-607 --seconds 30
.PHONY: bench-posedb
bench-posedb: $(BENCH_PDB)
bench: bench-posedb

$(BENCH_PDB): $(BENCH_PDB_DIR)/posedb_%.skdb: $(BUILD)/skeltrack
	@mkdir -p $(dir $@)
	@echo "posedb build $@"
	@t0=$$(date +%s.%N) && \
	$(BUILD)/skeltrack posedb build --model human --thin 0 $(BENCH_PDB_ARGS_$*) --out $@.tmp --quiet && \
	t1=$$(date +%s.%N) && mv $@.tmp $@ && \
	echo "skeltrack posedb build --model human --thin 0 $(BENCH_PDB_ARGS_$*) --out $(notdir $@)" > $@.txt && \
	awk -v a="$$t0" -v b="$$t1" 'BEGIN { printf "build_s: %.1f\n", b - a }' >> $@.txt

# ---- Table I by the paper's protocol (docs/posedb.md section 6) -------------
#   make tablei   human (170k and 34k poses: synthetic seeds 750-759, the BVH, the
#                 real recordings of $(DATA) tracked by skeltrack) and sheep
#                 (k-means-tracked synthetic sheep, seeds 750-752); every test
#                 frame without its recording's poses within +-2 s; the fixed
#                 frames per class, then the paper's sampling (206 poses drawn
#                 uniformly from the database, SAMPLE=paper).
#                 Output: $(BUILD)/tablei/{human,sheep}/summary_s*.txt (~25 min here)
.PHONY: tablei
tablei: $(BUILD)/skeltrack posedb
	S=$(BUILD)/skeltrack DATA=$(DATA) OUT=$(BUILD)/tablei/human STRIDE=1 bash tools/tablei.sh human
	S=$(BUILD)/skeltrack DATA=$(DATA) OUT=$(BUILD)/tablei/human STRIDE=5 bash tools/tablei.sh human
	S=$(BUILD)/skeltrack DATA=$(DATA) OUT=$(BUILD)/tablei/human STRIDE=1 SAMPLE=paper bash tools/tablei.sh human
	S=$(BUILD)/skeltrack DATA=$(DATA) OUT=$(BUILD)/tablei/human STRIDE=5 SAMPLE=paper bash tools/tablei.sh human
	S=$(BUILD)/skeltrack DATA=$(DATA) OUT=$(BUILD)/tablei/sheep STRIDE=1 bash tools/tablei.sh sheep
	S=$(BUILD)/skeltrack DATA=$(DATA) OUT=$(BUILD)/tablei/sheep STRIDE=1 SAMPLE=paper bash tools/tablei.sh sheep

# make fuzz FUZZ_S=60: every tests/fuzz/fuzz_*.c under libFuzzer (clang), FUZZ_S
# seconds each; objects, corpora and findings under $(BUILD)/fuzz (tools/fuzz.sh)
FUZZ_S       ?= 60
FUZZ_TIMEOUT ?= 30
FUZZ_JOBS    ?= 1
FUZZ_CC      ?= clang
.PHONY: fuzz
fuzz:
	@FUZZ_S=$(FUZZ_S) FUZZ_TIMEOUT=$(FUZZ_TIMEOUT) FUZZ_JOBS=$(FUZZ_JOBS) FUZZ_CC=$(FUZZ_CC) \
		FUZZ_DIR=$(BUILD)/fuzz DATA=$(DATA) $(if $(FUZZ_TARGETS),FUZZ_TARGETS="$(FUZZ_TARGETS)") bash tools/fuzz.sh

# make golden-update: rewrite tests/golden/ from the current code on purpose
# (tools/golden-update.sh); review `git diff tests/golden/`, then commit it
.PHONY: golden-update
golden-update: cmocka
	@BUILD=$(BUILD) MAKE="$(MAKE)" sh tools/golden-update.sh

clean:
	rm -rf $(BUILD)

# ---- hub firmware: bare-metal Cortex-M7 under qemu mps2-an500 (docs/hub.md) ----
#   make firmware              build/hub/skeltrack-hub.elf (+ .map, .su files)
#   make firmware-run REC=F    F (c3d/trc) -> wire frames -> qemu -> results file
#   make hub-test              host loop vs firmware on a synthetic sheep
ARM_CC     ?= arm-none-eabi-gcc
ARM_SIZE   ?= arm-none-eabi-size
QEMU_ARM   ?= qemu-system-arm
HUB_BUILD   = $(BUILD)/hub
HUB_ARCH    = -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb
HUB_CFLAGS  = $(STD) $(WARN) -Werror $(OPT) $(FPFLAGS) $(HUB_ARCH) -ffunction-sections -fdata-sections \
              -fstack-usage -fcallgraph-info=su
HUB_LDFLAGS = $(HUB_ARCH) -nostartfiles --specs=nano.specs -T port/hub/hub.ld -Wl,--gc-sections \
              -Wl,-Map=$(HUB_BUILD)/skeltrack-hub.map -Wl,--print-memory-usage
HUB_SRC     = $(CORE_SRC) port/sk_loop.c port/sk_wire.c $(wildcard port/hub/*.c)
HUB_OBJ     = $(patsubst %.c,$(HUB_BUILD)/obj/%.o,$(HUB_SRC))
HUB_ELF     = $(HUB_BUILD)/skeltrack-hub.elf
HUB_TIMEOUT ?= 600
HUB_OUT    ?= $(HUB_BUILD)/run/results.skw

.PHONY: firmware firmware-run hub-test
firmware: $(HUB_ELF)

$(HUB_BUILD)/obj/%.o: %.c $(wildcard core/include/skeltrack/*.h port/*.h port/hub/*.h)
	@mkdir -p $(dir $@)
	$(ARM_CC) $(CPPFLAGS_CORE) -Iport -Iport/hub $(HUB_CFLAGS) -c $< -o $@

$(HUB_ELF): $(HUB_OBJ) port/hub/hub.ld
	$(ARM_CC) $(HUB_LDFLAGS) -o $@ $(HUB_OBJ) -lm
	$(ARM_SIZE) $@

firmware-run: firmware $(BUILD)/skeltrack
	@test -n "$(REC)" || { echo "usage: make firmware-run REC=recording.(c3d|trc) [HUB_OUT=results.skw]"; exit 2; }
	@BUILD=$(BUILD) QEMU_ARM=$(QEMU_ARM) HUB_TIMEOUT=$(HUB_TIMEOUT) sh tools/hub_run.sh "$(REC)" "$(HUB_OUT)"

hub-test:
	@BUILD=$(BUILD) MAKE="$(MAKE)" ARM_CC=$(ARM_CC) QEMU_ARM=$(QEMU_ARM) HUB_TIMEOUT=$(HUB_TIMEOUT) sh tools/hub_test.sh

$(HUB_BUILD)/hub-compare: port/tools/hub_compare.c port/sk_wire.c $(wildcard port/*.h core/include/skeltrack/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_CORE) -Iport $(CFLAGS_HOST) -o $@ port/tools/hub_compare.c port/sk_wire.c -lm

# libm probe: which float functions differ between newlib (hub) and the host libc
HUB_PROBE_OBJ = $(HUB_BUILD)/obj/port/tools/libm_probe.o $(HUB_BUILD)/obj/port/hub/startup.o $(HUB_BUILD)/obj/port/hub/semihost.o
$(HUB_BUILD)/libm-probe.elf: $(HUB_PROBE_OBJ) port/hub/hub.ld
	$(ARM_CC) $(HUB_ARCH) -nostartfiles --specs=nano.specs -T port/hub/hub.ld -Wl,--gc-sections -o $@ $(HUB_PROBE_OBJ) -lm
$(HUB_BUILD)/libm-probe-host: port/tools/libm_probe.c
	@mkdir -p $(dir $@)
	$(CC) -DPROBE_HOST $(CFLAGS_HOST) -o $@ $< -lm

