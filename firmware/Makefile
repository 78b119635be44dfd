# The kit AGV's firmware.
#   make avr      the ATmega328P image (build/avr/firmware.hex) and its flash and RAM use
#   make host     the same firmware for this machine, and its unit tests
#   make test     build for this machine and run the unit tests
#   make routes   regenerate generated/routes.h from the floor graph
# BUILD=DIR puts the outputs elsewhere; ROUTES=DIR builds with the routes.h found there;
# FACTORY_SIM=... names the factory-sim command.

BUILD ?= build
ROUTES ?= generated
START ?= sw
FACTORY_SIM ?= factory-sim
CC ?= cc
AVR_CC ?= avr-gcc
AVR_OBJCOPY ?= avr-objcopy
AVR_SIZE ?= avr-size
MCU ?= atmega328p
F_CPU ?= 16000000UL
FLASH_BUDGET ?= 16384
RAM_BUDGET ?= 1024

WARN = -std=c99 -pedantic -Wall -Wextra -Werror
INCLUDES = -Isrc -I$(ROUTES)
CORE = src/line.c src/interp.c src/round.c src/tables.c
HEADERS = $(wildcard src/*.h) $(ROUTES)/routes.h
HOST_CFLAGS ?= -O2 -g

.PHONY: all avr host test routes clean
all: host

host: $(BUILD)/host/firmware $(BUILD)/host/unit_tests

test: host
	$(BUILD)/host/unit_tests

$(BUILD)/host/firmware: $(CORE) src/main.c src/hal_host.c $(HEADERS)
	@mkdir -p $(@D)
	$(CC) $(WARN) $(HOST_CFLAGS) $(INCLUDES) -o $@ $(filter %.c,$^)

$(BUILD)/host/unit_tests: $(CORE) test/unit_tests.c $(HEADERS)
	@mkdir -p $(@D)
	$(CC) $(WARN) $(HOST_CFLAGS) $(INCLUDES) -o $@ $(filter %.c,$^)

avr: $(BUILD)/avr/firmware.hex
	$(AVR_SIZE) $(BUILD)/avr/firmware.elf
	@$(AVR_SIZE) $(BUILD)/avr/firmware.elf | awk -v flash=$(FLASH_BUDGET) -v ram=$(RAM_BUDGET) \
	  'NR == 2 { f = $$1 + $$2; r = $$2 + $$3; \
	    printf "flash %d of %d bytes, static RAM %d of %d bytes\n", f, flash, r, ram; \
	    if (f > flash || r > ram) { print "over budget"; exit 1 } }'

$(BUILD)/avr/firmware.elf: $(CORE) src/main.c src/hal_avr.c $(HEADERS)
	@mkdir -p $(@D)
	$(AVR_CC) $(WARN) -Os -mmcu=$(MCU) -DF_CPU=$(F_CPU) -ffunction-sections -fdata-sections \
	  -Wl,--gc-sections $(INCLUDES) -o $@ $(filter %.c,$^)

$(BUILD)/avr/firmware.hex: $(BUILD)/avr/firmware.elf
	$(AVR_OBJCOPY) -O ihex -R .eeprom $< $@

routes:
	$(FACTORY_SIM) export-routes --format c --start $(START) -o generated/routes.h

clean:
	rm -rf $(BUILD)
