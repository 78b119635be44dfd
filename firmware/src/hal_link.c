/* The hardware in the loop: a simulator plays the robot's hardware over the kit's HiL frames,
 * one exchange per 40 ms step (docs/firmware.md lists the channels).
 *   sim -> firmware:  I  IR1..IR5 as 6-bit darkness (IR1 in bits 0-5 ... IR5 in 24-29),
 *                        the microswitch in bit 31
 *                     t  the tag type the RFID reader sees (0 when none)
 *                     G  go: one control step; the value is the step's sequence number
 *   firmware -> sim:  M, Q  left and right motor PWM, -255..255 (two's complement)
 *                     L  magnet;  X  crossings counted;  K  frames dropped so far
 *                     s  state | route << 8 | action << 16 | sequence << 24, last of the step
 * Inputs hold their last value when a frame is lost. */
#include "frames.h"
#include "hal.h"
#include "link.h"
#include "motor.h"

#define SENSOR_BITS 6u
#define SENSOR_MAX 63u
#define TOUCH_BIT 31u

static frame_reader_t reader;
static uint32_t sensed;   /* the last I frame */
static uint8_t tag;
static uint8_t sequence;

void hal_init(void)
{
    link_init();
}

bool hal_read_inputs(agv_inputs_t *in, bool read_part)
{
    uint8_t i;
    for (;;) {
        int c = link_getc();
        if (c < 0) {
            return false;
        }
        if (!frame_feed(&reader, (char)c)) {
            continue;
        }
        if (reader.channel == 'I') {
            sensed = reader.value;
        } else if (reader.channel == 't') {
            tag = (uint8_t)(reader.value > PART_UNKNOWN ? PART_UNKNOWN : reader.value);
        } else if (reader.channel == 'G') {
            sequence = (uint8_t)reader.value;
            break;
        } else {
            reader.dropped++;   /* a channel this firmware does not take */
        }
    }
    for (i = 0; i < LINE_SENSORS; i++) {
        uint32_t v = (sensed >> (SENSOR_BITS * i)) & SENSOR_MAX;
        in->line[i] = (uint16_t)(v * 1023u / SENSOR_MAX);
    }
    in->touch = (sensed >> TOUCH_BIT) & 1u;
    in->part = read_part ? tag : PART_MISSING;
    return true;
}

void hal_write_outputs(const agv_outputs_t *out)
{
    frame_write('M', (uint32_t)(int32_t)motor_pwm(out->left_mmps), link_putc);
    frame_write('Q', (uint32_t)(int32_t)motor_pwm(out->right_mmps), link_putc);
    frame_write('L', out->magnet, link_putc);
    frame_write('X', out->crossings, link_putc);
    frame_write('K', reader.dropped, link_putc);
    frame_write('s', (uint32_t)out->state | (uint32_t)out->route << 8
                     | (uint32_t)out->action << 16 | (uint32_t)sequence << 24, link_putc);
    link_putc('\n');
    link_flush();
}

void hal_wait_step(void)
{
    /* the simulator paces the steps: each G frame is one */
}
