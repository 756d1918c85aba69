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

$(BUILD)/core/%.o: core/src/%.c $(wildcard core/include/skeltrack/*.h)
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

demo: all
	@BUILD=$(BUILD) sh tools/demo.sh

eval: all
	@BUILD=$(BUILD) SKELTRACK_DATA=$(DATA) sh tools/eval.sh

bench: all
	@BUILD=$(BUILD) sh tools/bench.sh

clean:
	rm -rf $(BUILD)
