# Builds the generated kernels, the generated embedded API and the C harness. Plain make,
# no Python.
#   make -C codegen                 static + shared library, fj_sim, fj_bench, fj_api_test,
#                                   and libfjharness.so (the square runner, for Python)
#   make -C codegen CC=clang BUILD=../build/c-clang
#   make -C codegen SAN=1 BUILD=../build/c-san   (-fsanitize=address,undefined)
#   make -C codegen GEN=/path/to/generated       (C from fjm codegen --out DIR)
#   make -C codegen kernels GEN=... BUILD=...    the kernels alone (any configuration)
#   make -C codegen library GEN=... BUILD=...    libfjmodel.a: kernels + embedded API
#   make -C codegen shared GEN=... BUILD=...     libfjmodel.so: the same, shared
#   make -C codegen single GEN=... BUILD=...     a --precision single export: libfjmodel.a
#                                                with -Wdouble-promotion -Wfloat-conversion
#                                                (no double anywhere), and fj_api_test
#   make -C codegen fuzz CC=clang BUILD=...      the libFuzzer targets (fuzz_controller,
#                                                fuzz_square), with ASan and UBSan
CC     ?= gcc
BUILD  ?= ../build/c
GEN    ?= ../generated_c
STRICT := -std=c99 -Wall -Wextra -Werror -pedantic
OPT    ?= -O2
# CasADi's generated functions take iw, w and mem arguments they do not use: the only
# warning relaxed, and for the generated files only.
GENFLAGS := -Wno-unused-parameter
ifeq ($(SAN),1)
  OPT := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
  LDSAN := -fsanitize=address,undefined
endif
# each object's stack use beside it (<object>.su, gcc and clang; the code is the same
# with or without it): what fjm c-report reads. STACK=0 for a compiler without the flag.
STACK  ?= 1
ifeq ($(STACK),1)
  OPT += -fstack-usage
endif
WARN   ?=
# -fno-semantic-interposition: CasADi's helpers (casadi_sq, casadi_fmax) are global
# functions, which -fPIC alone calls instead of inlining (the linear forward dynamics took
# 1.11-1.18x the same equations built without -fPIC; the same values, bit for bit)
CFLAGS := $(STRICT) $(WARN) $(OPT) -fPIC -fno-semantic-interposition -I$(GEN) -Iharness

# the registry, the closed-loop and the controller tables (tables of pointers) serve the
# harness, not the embedded library
TABLES  := $(GEN)/fj_registry.c $(GEN)/fj_closed_loops.c $(GEN)/fj_controllers.c
# the embedded API (generated from templates, not by CasADi): compiled without GENFLAGS
API_SRC := $(GEN)/fj_controller.c
KERNEL_SRC := $(sort $(filter-out $(TABLES) $(API_SRC),$(wildcard $(GEN)/fj_*.c)))
GEN_SRC := $(KERNEL_SRC) $(API_SRC)
GEN_OBJ := $(patsubst $(GEN)/%.c,$(BUILD)/gen/%.o,$(KERNEL_SRC))
API_OBJ := $(BUILD)/api/fj_controller.o
LIB_OBJ := $(GEN_OBJ) $(API_OBJ)
HARNESS_OBJ := $(BUILD)/harness/fj_square.o $(BUILD)/gen/fj_closed_loops.o \
               $(BUILD)/api/fj_controllers.o

.PHONY: all kernels library shared single fuzz clean
all: $(BUILD)/libfjmodel.a $(BUILD)/libfjmodel.so $(BUILD)/libfjharness.so $(BUILD)/fj_sim \
     $(BUILD)/fj_bench $(BUILD)/fj_api_test

kernels: $(BUILD)/libfjkernels.so

library: $(BUILD)/libfjmodel.a

shared: $(BUILD)/libfjmodel.so

single:
	$(MAKE) library $(BUILD)/libfjmodel.so WARN="-Wdouble-promotion -Wfloat-conversion"
	$(MAKE) $(BUILD)/fj_api_test

FUZZFLAGS := -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
FUZZCOMPILE := $(STRICT) $(GENFLAGS) -g -O1 -fsanitize=fuzzer-no-link,address,undefined \
               -fno-sanitize-recover=all -I$(GEN) -Iharness
# each target's objects: the kernels its entry point includes (the embedded API's laws and
# reference models; the closed loops' steps and outputs), not the whole export (the plant's
# dynamics, mass matrices, kinematics are called by neither; instrumented, they were ~40 %
# of the build). One object per source (built in parallel with make -j).
fuzz_includes = $(filter $(GEN_SRC),$(wildcard $(patsubst %,$(GEN)/%.c,$(shell \
                  sed -n 's/^.include "\(fj_[A-Za-z0-9_]*\)\.h".*/\1/p' $(1)))))
fuzz_objects = $(patsubst $(GEN)/%.c,$(BUILD)/fuzzobj/gen/%.o,$(call fuzz_includes,$(1)))
fuzz: $(BUILD)/fuzz_controller $(BUILD)/fuzz_square

$(BUILD)/fuzz_controller: $(BUILD)/fuzzobj/harness/fuzz_controller.o \
                          $(call fuzz_objects,$(API_SRC)) $(BUILD)/fuzzobj/gen/fj_controller.o
	$(CC) $(FUZZFLAGS) -o $@ $^ -lm

$(BUILD)/fuzz_square: $(BUILD)/fuzzobj/harness/fuzz_square.o \
                      $(BUILD)/fuzzobj/harness/fj_square.o \
                      $(BUILD)/fuzzobj/gen/fj_closed_loops.o \
                      $(call fuzz_objects,$(GEN)/fj_closed_loops.c)
	$(CC) $(FUZZFLAGS) -o $@ $^ -lm

$(BUILD)/fuzzobj/gen/%.o: $(GEN)/%.c $(wildcard $(GEN)/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(FUZZCOMPILE) -c $< -o $@

$(BUILD)/fuzzobj/harness/%.o: harness/%.c $(wildcard harness/*.h) \
                              $(wildcard $(GEN)/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(FUZZCOMPILE) -c $< -o $@

$(BUILD)/libfjkernels.so: $(GEN_OBJ)
	$(CC) -shared $(LDSAN) -o $@ $^ -lm

$(BUILD)/gen/%.o: $(GEN)/%.c $(wildcard $(GEN)/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(GENFLAGS) -c $< -o $@

$(BUILD)/api/%.o: $(GEN)/%.c $(wildcard $(GEN)/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/harness/%.o: harness/%.c $(wildcard harness/*.h) \
                      $(wildcard $(GEN)/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/libfjmodel.a: $(LIB_OBJ)
	rm -f $@
	ar rcs $@ $^

$(BUILD)/libfjmodel.so: $(LIB_OBJ)
	$(CC) -shared $(LDSAN) -o $@ $^ -lm

$(BUILD)/libfjharness.so: $(HARNESS_OBJ) $(LIB_OBJ)
	$(CC) -shared $(LDSAN) -o $@ $^ -lm

$(BUILD)/fj_sim: $(BUILD)/harness/fj_sim.o $(HARNESS_OBJ) $(BUILD)/libfjmodel.a
	$(CC) $(LDSAN) -o $@ $^ -lm

$(BUILD)/fj_bench: $(BUILD)/harness/fj_bench.o $(BUILD)/gen/fj_registry.o \
                   $(BUILD)/api/fj_controllers.o $(BUILD)/libfjmodel.a
	$(CC) $(LDSAN) -o $@ $^ -lm

$(BUILD)/fj_api_test: $(BUILD)/harness/fj_api_test.o $(BUILD)/api/fj_controllers.o \
                      $(BUILD)/libfjmodel.a
	$(CC) $(LDSAN) -o $@ $^ -lm

clean:
	rm -rf $(BUILD)
