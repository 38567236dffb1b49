# SPDX-License-Identifier: MIT
# wlgen.mk: the C that wlgen generates for your vehicles, for plain GNU Make.
#
#   # required: one or more vehicle files
#   WLGEN_VEHICLES := rover.yaml
#   # optional: where the C goes (default wlgen-out) and float (default) or double (adds -DWL_DOUBLE)
#   WLGEN_OUTPUT_DIR := build/wlgen
#   WLGEN_PRECISION := float
#   # optional: all (default), position (-DWL_NO_TWO_ARC) or velocity (-DWL_NO_POSITION): docs/c-api.md
#   WLGEN_FEATURES := all
#   include path/to/wlgen/cmake/wlgen.mk
#
#   firmware: main.o $(WLGEN_LIB)
#   	$(CC) $(LDFLAGS) -o $@ main.o $(WLGEN_LIB) $(WLGEN_LDLIBS)
#   main.o: CPPFLAGS += $(WLGEN_CPPFLAGS)
#   main.o: $(WLGEN_HEADERS)
#
# It defines WLGEN_OUTPUTS (every file generate writes, from `wlgen generate --list-outputs`),
# WLGEN_SOURCES, WLGEN_HEADERS, WLGEN_CPPFLAGS (-I for wl/ and each vehicle folder, -DWL_DOUBLE, -DWL_NO_TWO_ARC or -DWL_NO_POSITION,
# and the wheel-module macros the vehicles allow, WLGEN_LEAVE_OUT: `wlgen generate --list-defines`),
# WLGEN_OBJS, WLGEN_LIB (a static library of them, built with $(CC) $(CFLAGS) and $(AR)) and
# WLGEN_LDLIBS (-lm). `wlgen generate` runs when a vehicle file or wlgen itself changed; it rewrites only
# files whose contents change, so only those recompile. Cross-compile by setting CC, AR and CFLAGS as
# usual (e.g. CC=arm-none-eabi-gcc AR=arm-none-eabi-ar CFLAGS="-mcpu=cortex-m4 -mthumb -mfloat-abi=hard
# -mfpu=fpv4-sp-d16 -Os"): newlib's libm is linked with -lm as on the host.
#
# Which wlgen runs: WLGEN if set (e.g. WLGEN := wlgen); otherwise the wlgen checkout this file belongs to
# (run by $(WLGEN_PYTHON), default python3); otherwise `python3 -m wlgen.cli`.

_wlgen_default_goal := $(.DEFAULT_GOAL)
WLGEN_MK_ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))..)
WLGEN_PYTHON ?= python3
ifeq ($(wildcard $(WLGEN_MK_ROOT)/wlgen/cli.py),)
WLGEN ?= $(WLGEN_PYTHON) -m wlgen.cli
WLGEN_SELF :=
else
WLGEN ?= PYTHONPATH=$(WLGEN_MK_ROOT) $(WLGEN_PYTHON) -m wlgen.cli
WLGEN_SELF := $(wildcard $(WLGEN_MK_ROOT)/wlgen/*.py $(WLGEN_MK_ROOT)/wlgen/*/*.py $(WLGEN_MK_ROOT)/templates/*.jinja \
                         $(WLGEN_MK_ROOT)/csrc/*.c $(WLGEN_MK_ROOT)/csrc/*.h)
endif
WLGEN_OUTPUT_DIR ?= wlgen-out
WLGEN_PRECISION ?= float
WLGEN_FEATURES ?= all
# A comment after a value leaves spaces in it (`X := dir   # note` is "dir   "): strip them.
override WLGEN_OUTPUT_DIR := $(strip $(WLGEN_OUTPUT_DIR))
override WLGEN_PRECISION := $(strip $(WLGEN_PRECISION))
override WLGEN_FEATURES := $(strip $(WLGEN_FEATURES))
WLGEN_BUILD_DIR ?= $(WLGEN_OUTPUT_DIR)/obj
override WLGEN_BUILD_DIR := $(strip $(WLGEN_BUILD_DIR))

ifeq ($(strip $(WLGEN_VEHICLES)),)
$(error wlgen.mk: set WLGEN_VEHICLES to your vehicle file(s) before including it)
endif
ifeq ($(filter float double,$(WLGEN_PRECISION)),)
$(error wlgen.mk: WLGEN_PRECISION must be float or double, not '$(WLGEN_PRECISION)')
endif
ifeq ($(filter all position velocity,$(WLGEN_FEATURES)),)
$(error wlgen.mk: WLGEN_FEATURES must be all, position (no 2-arc) or velocity (velocity driving only), not '$(WLGEN_FEATURES)')
endif

WLGEN_OUTPUTS := $(shell $(WLGEN) generate --list-outputs $(WLGEN_VEHICLES) -o $(WLGEN_OUTPUT_DIR) || echo WLGEN-FAILED)
ifneq ($(filter WLGEN-FAILED,$(WLGEN_OUTPUTS)),)
$(error wlgen.mk: `$(WLGEN) generate --list-outputs $(WLGEN_VEHICLES)` failed (its message is above))
endif
WLGEN_LEAVE_OUT := $(shell $(WLGEN) generate --list-defines $(WLGEN_VEHICLES) -o $(WLGEN_OUTPUT_DIR) || echo WLGEN-FAILED)
ifneq ($(filter WLGEN-FAILED,$(WLGEN_LEAVE_OUT)),)
$(error wlgen.mk: `$(WLGEN) generate --list-defines $(WLGEN_VEHICLES)` failed (its message is above))
endif
WLGEN_SOURCES := $(filter %.c,$(WLGEN_OUTPUTS))
WLGEN_HEADERS := $(filter %.h,$(WLGEN_OUTPUTS))
WLGEN_CPPFLAGS := $(addprefix -I,$(sort $(patsubst %/,%,$(dir $(WLGEN_SOURCES) $(WLGEN_HEADERS))))) \
                  $(if $(filter double,$(WLGEN_PRECISION)),-DWL_DOUBLE) \
                  $(if $(filter position,$(WLGEN_FEATURES)),-DWL_NO_TWO_ARC) \
                  $(if $(filter velocity,$(WLGEN_FEATURES)),-DWL_NO_POSITION) \
                  $(addprefix -D,$(WLGEN_LEAVE_OUT))
WLGEN_OBJS := $(patsubst $(WLGEN_OUTPUT_DIR)/%.c,$(WLGEN_BUILD_DIR)/%.o,$(WLGEN_SOURCES))
WLGEN_LIB := $(WLGEN_BUILD_DIR)/libwlgen.a
WLGEN_LDLIBS := -lm
WLGEN_STAMP := $(WLGEN_OUTPUT_DIR)/.wlgen-stamp

# generate runs once for all files (the stamp); a file it left unchanged keeps its old mtime, and the
# empty recipe below lets Make see that, so its object is not rebuilt.
$(WLGEN_STAMP): $(WLGEN_VEHICLES) $(WLGEN_SELF)
	$(WLGEN) generate --prune $(WLGEN_VEHICLES) -o $(WLGEN_OUTPUT_DIR)
	@touch $@
$(WLGEN_OUTPUTS): $(WLGEN_STAMP) ;

# Each object depends on its source and (through the compiler's -MMD list) on the headers it includes.
$(WLGEN_BUILD_DIR)/%.o: $(WLGEN_OUTPUT_DIR)/%.c | $(WLGEN_STAMP)
	@mkdir -p $(dir $@)
	$(CC) -std=c99 $(CFLAGS) $(WLGEN_CPPFLAGS) -MMD -MP -c $< -o $@
-include $(WLGEN_OBJS:.o=.d)

$(WLGEN_LIB): $(WLGEN_OBJS)
	@rm -f $@
	$(AR) rcs $@ $^

.PHONY: wlgen-generate wlgen-check
wlgen-generate: $(WLGEN_STAMP)
# For CI: fail when the generated folder is not what this wlgen writes for the vehicle files.
wlgen-check:
	$(WLGEN) generate --check --prune $(WLGEN_VEHICLES) -o $(WLGEN_OUTPUT_DIR)

# Including this file does not change the default goal: the includer's first target stays the default.
.DEFAULT_GOAL := $(_wlgen_default_goal)
