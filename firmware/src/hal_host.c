/* The host's hardware: one line per step on standard input,
 *     IR1 IR2 IR3 IR4 IR5 TOUCH PART       (darkness 0..1023, 0/1, the tag type when asked)
 * and one line per step on standard output,
 *     LEFT_MMPS RIGHT_MMPS MAGNET READ STATE ROUTE ACTION CROSSINGS
 * so a simulator can drive the firmware in lockstep through a pipe. */
#include <stdio.h>

#include "hal.h"

void hal_init(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
}

bool hal_read_inputs(agv_inputs_t *in, bool read_part)
{
    unsigned v[LINE_SENSORS], touch, part;
    unsigned i;
    if (scanf("%u %u %u %u %u %u %u", &v[0], &v[1], &v[2], &v[3], &v[4], &touch, &part) != 7) {
        return false;
    }
    for (i = 0; i < LINE_SENSORS; i++) {
        in->line[i] = (uint16_t)(v[i] > 1023u ? 1023u : v[i]);
    }
    in->touch = touch != 0;
    in->part = read_part ? (uint8_t)part : PART_MISSING;
    return true;
}

void hal_write_outputs(const agv_outputs_t *out)
{
    printf("%d %d %u %u %u %u %u %u\n", out->left_mmps, out->right_mmps, (unsigned)out->magnet,
           (unsigned)out->read_part, (unsigned)out->state, (unsigned)out->route,
           (unsigned)out->action, (unsigned)out->crossings);
}

void hal_wait_step(void)
{
    /* the host runs in lockstep with its input: each line is one step */
}
