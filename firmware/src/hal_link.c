/* The hardware in the loop: a simulator plays the robot's hardware over the HiL frames
 * (frames.h), one exchange per 40 ms step (docs/firmware.md lists the fields).
 *   sim -> firmware:  I  IR1..IR5 as 6-bit darkness (0..63), the microswitch (0/1), the tag
 *                        type the RFID reader sees (0..4, 0 when none); the sequence number
 *                        is the step's
 *   firmware -> sim:  O  left and right motor PWM (-255..255), magnet, crossings counted,
 *                        state, route, action, frames dropped so far; the step's sequence
 *                        number
 *                     N  a frame was dropped: send it again (the frames dropped so far)
 * A frame that fails its check or holds a value out of range is dropped, counted and asked for
 * again, never applied. Inputs that come again with the last step's sequence number (the
 * reply to them was lost) get that step's reply again: each step is taken exactly once. */
#include "frames.h"
#include "hal.h"
#include "link.h"
#include "motor.h"

#define SENSOR_MAX 63u

static frame_reader_t reader;
static agv_outputs_t replied;   /* the last step's outputs */
static bool stepped;            /* whether there was a last step */
static uint8_t sequence;        /* its sequence number */

static void put_word(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v >> 8);
    p[1] = (uint8_t)v;
}

static void send(uint8_t kind, const agv_outputs_t *out)
{
    uint8_t p[FRAME_OUTPUTS_PAYLOAD] = {0};
    if (out != 0) {
        put_word(p, (uint16_t)motor_pwm(out->left_mmps));
        put_word(p + 2, (uint16_t)motor_pwm(out->right_mmps));
        p[4] = out->magnet;
        p[5] = out->crossings;
        p[6] = out->state;
        p[7] = out->route;
        p[8] = out->action;
    }
    put_word(p + 9, reader.dropped);
    frame_write(kind, sequence, p, FRAME_OUTPUTS_PAYLOAD, link_putc);
    link_flush();
}

static bool inputs_in_range(const uint8_t *p)
{
    uint8_t i;
    for (i = 0; i < LINE_SENSORS; i++) {
        if (p[i] > SENSOR_MAX) {
            return false;
        }
    }
    return p[5] <= 1u && p[6] <= PART_UNKNOWN;
}

void hal_init(void)
{
    link_init();
}

bool hal_read_inputs(agv_inputs_t *in, bool read_part)
{
    const uint8_t *p = frame_payload(&reader);
    uint8_t i, got;
    for (;;) {
        int c = link_getc();
        if (c < 0) {
            return false;
        }
        got = frame_feed(&reader, (uint8_t)c);
        if (got == FRAME_OK && (frame_kind(&reader) != FRAME_KIND_INPUTS
                                || !inputs_in_range(p))) {
            reader.dropped++;
            got = FRAME_BAD;
        }
        if (got == FRAME_BAD) {
            send(FRAME_KIND_ASK_AGAIN, 0);
        } else if (got == FRAME_OK && stepped && frame_sequence(&reader) == sequence) {
            send(FRAME_KIND_OUTPUTS, &replied);   /* its reply was lost: the same again */
        } else if (got == FRAME_OK) {
            break;
        }
    }
    sequence = frame_sequence(&reader);
    for (i = 0; i < LINE_SENSORS; i++) {
        in->line[i] = (uint16_t)(p[i] * 1023u / SENSOR_MAX);
    }
    in->touch = p[5] != 0u;
    in->part = read_part ? p[6] : PART_MISSING;
    return true;
}

void hal_write_outputs(const agv_outputs_t *out)
{
    replied = *out;
    stepped = true;
    send(FRAME_KIND_OUTPUTS, out);
}

void hal_wait_step(void)
{
    /* the simulator paces the steps: each inputs frame is one */
}
