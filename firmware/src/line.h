/* The kit's line sensor maths: five reflective sensors 16 mm apart across the robot. */
#ifndef LINE_H
#define LINE_H

#include <stdbool.h>
#include <stdint.h>

#include "agv.h"

#define LINE_PITCH_DMM 160          /* sensor pitch, tenths of a millimetre */
#define LINE_HALF_WIDTH_DMM 150     /* half of a 30 mm line (2019-2022 fields) */
#define LINE_OFFSET 100u            /* darkness below this is the white floor */
#define LINE_THRESHOLD 512u         /* a sensor at or above this is on the line */
#define CROSSING_SAMPLES 3u         /* saturated samples in a row that make a crossing */

#define LINE_CENTRE 0u
#define LINE_LEFT 1u
#define LINE_RIGHT 2u

/* Where the line's centre is, in tenths of a millimetre right of the sensor's middle, worked out
 * from both edges (LINE_CENTRE) or from one edge only, so that a line branching off on the other
 * side does not pull the robot. False when no sensor sees the line. */
bool line_position(const uint16_t line[LINE_SENSORS], uint8_t mode, int16_t *dmm);

/* True when the middle sensor is on a line: how a turn knows it has found one. */
bool line_under_middle(const uint16_t line[LINE_SENSORS]);

typedef struct {
    uint8_t run;      /* saturated samples in a row */
} crossing_t;

/* Feed one sample; true on the sample that completes a crossing (total / max > 2.5 for
 * CROSSING_SAMPLES samples in a row); a crossing is counted once until the sensors clear. */
bool crossing_update(crossing_t *c, const uint16_t line[LINE_SENSORS]);

#endif
