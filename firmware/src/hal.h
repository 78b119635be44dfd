/* The hardware the AGV's logic runs on: the ATmega328P on the kit robot (hal_avr.c), or this
 * machine, stepped by lines on standard input (hal_host.c). */
#ifndef HAL_H
#define HAL_H

#include <stdbool.h>

#include "agv.h"

void hal_init(void);

/* Sample the sensors for one step; read the RFID tag too when `read_part`. False when there
 * are no more inputs (the host's input has ended). */
bool hal_read_inputs(agv_inputs_t *in, bool read_part);

void hal_write_outputs(const agv_outputs_t *out);

/* Wait for the next 40 ms step. */
void hal_wait_step(void);

#endif
