#include "line.h"

static int16_t sensor_x(uint8_t i)
{
    return (int16_t)(((int16_t)i - 2) * LINE_PITCH_DMM);
}

static uint16_t weight(uint16_t darkness)
{
    return darkness > LINE_OFFSET ? (uint16_t)(darkness - LINE_OFFSET) : 0u;
}

/* Where darkness crosses the threshold between sensor `out` (below) and `in` (at or above). */
static int16_t edge_between(const uint16_t line[LINE_SENSORS], uint8_t out, uint8_t in)
{
    int32_t frac = (int32_t)(LINE_THRESHOLD - line[out]) * LINE_PITCH_DMM
                   / (int32_t)(line[in] - line[out]);
    int16_t step = (int16_t)(in > out ? frac : -frac);
    return (int16_t)(sensor_x(out) + step);
}

bool line_position(const uint16_t line[LINE_SENSORS], uint8_t mode, int16_t *dmm)
{
    uint8_t i;
    if (mode == LINE_CENTRE) {
        int32_t sum = 0, moment = 0;
        for (i = 0; i < LINE_SENSORS; i++) {
            sum += weight(line[i]);
            moment += (int32_t)weight(line[i]) * sensor_x(i);
        }
        if (sum == 0) {
            return false;
        }
        *dmm = (int16_t)(moment / sum);
        return true;
    }
    for (i = 0; i < LINE_SENSORS; i++) {
        uint8_t s = mode == LINE_LEFT ? i : (uint8_t)(LINE_SENSORS - 1u - i);
        if (line[s] >= LINE_THRESHOLD) {
            int16_t edge = i == 0 ? sensor_x(s)
                           : edge_between(line, mode == LINE_LEFT ? s - 1u : s + 1u, s);
            *dmm = (int16_t)(mode == LINE_LEFT ? edge + LINE_HALF_WIDTH_DMM
                                               : edge - LINE_HALF_WIDTH_DMM);
            return true;
        }
    }
    return false;
}

bool line_under_middle(const uint16_t line[LINE_SENSORS])
{
    return line[LINE_SENSORS / 2u] >= LINE_THRESHOLD;
}

bool crossing_update(crossing_t *c, const uint16_t line[LINE_SENSORS])
{
    uint32_t total = 0;
    uint16_t top = 0;
    uint8_t i;
    for (i = 0; i < LINE_SENSORS; i++) {
        uint16_t w = weight(line[i]);
        total += w;
        if (w > top) {
            top = w;
        }
    }
    if (top < LINE_THRESHOLD - LINE_OFFSET || 2u * total <= 5u * (uint32_t)top) {
        c->run = 0;
        return false;
    }
    if (c->run < CROSSING_SAMPLES) {
        c->run++;
        return c->run == CROSSING_SAMPLES;
    }
    return false;
}
