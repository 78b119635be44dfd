/* A competition round, after the thesis' Algorithms 1-2: go to the next incoming slot, read the
 * part there, then take it through the machines its type needs and on to the outgoing warehouse. */
#ifndef ROUND_H
#define ROUND_H

#include <stdint.h>

#include "agv.h"
#include "interp.h"

#define ROUTE_NONE 0xFFu

typedef struct {
    interp_t drive;
    uint8_t here;      /* place id where the robot stands (or last stood) */
    uint8_t target;    /* place id the current route leads to */
    uint8_t route;     /* the route being driven, ROUTE_NONE between routes */
    uint8_t part;      /* type of the part the robot deals with */
    uint8_t slot;      /* incoming slot being worked on, 0-based */
    uint8_t delivered; /* parts put in the outgoing warehouse */
    uint8_t state;     /* AGV_RUNNING, AGV_FINISHED or AGV_ERROR */
} agv_t;

void agv_init(agv_t *agv);

/* One 40 ms control step of the whole robot. */
void agv_step(agv_t *agv, const agv_inputs_t *in, agv_outputs_t *out);

/* The route from place `from` to place `to`, or ROUTE_NONE. */
uint8_t route_find(uint8_t from, uint8_t to);

/* Algorithm 2's choice: the next place to go to from where the robot stands, knowing the part
 * type (read at an incoming slot, or made by the machine it comes from). ROUTE_NO_PLACE when
 * the round is over. Updates the slot, delivery count and part type. */
uint8_t round_next_place(agv_t *agv);

#endif
