/* The kit AGV's firmware: one round, one 40 ms step at a time. */
#include "hal.h"
#include "round.h"

int main(void)
{
    static agv_t agv;   /* static, so the size report counts it */
    agv_inputs_t in = {{0}, false, PART_MISSING};
    agv_outputs_t out = {0, 0, false, false, AGV_RUNNING, 0, 0, 0};
    hal_init();
    agv_init(&agv);
    while (hal_read_inputs(&in, out.read_part)) {
        agv_step(&agv, &in, &out);
        hal_write_outputs(&out);
        hal_wait_step();
    }
    return 0;
}
