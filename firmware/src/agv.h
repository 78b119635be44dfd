/* What the AGV's logic sees and does in one 40 ms control step: the interface the hardware,
 * the host program and a simulator in the loop all drive. */
#ifndef AGV_H
#define AGV_H

#include <stdbool.h>
#include <stdint.h>

#define LINE_SENSORS 5u

/* part types as the kit firmware numbers its RFID tags */
#define PART_MISSING 0u
#define PART_RAW 1u
#define PART_SEMI 2u
#define PART_PROCESSED 3u
#define PART_UNKNOWN 4u

/* the state of a round */
#define AGV_RUNNING 0u
#define AGV_FINISHED 1u
#define AGV_ERROR 2u

typedef struct {
    uint16_t line[LINE_SENSORS]; /* darkness 0 (white) .. 1023 (black), IR1 (leftmost) first */
    bool touch;                  /* the front microswitch */
    uint8_t part;                /* the tag read, when the last step asked for a reading */
} agv_inputs_t;

typedef struct {
    int16_t left_mmps;           /* wheel speeds, forward positive */
    int16_t right_mmps;
    bool magnet;
    bool read_part;              /* read the tag before the next step */
    uint8_t state;               /* AGV_RUNNING, AGV_FINISHED or AGV_ERROR */
    uint8_t route;               /* the route being driven (ROUTE_COUNT when none) */
    uint8_t action;              /* its action being carried out */
    uint8_t crossings;           /* crossings counted in the current action */
} agv_outputs_t;

#endif
