/* Tuning of the kit AGV's firmware. The route timing (speeds, magnet and RFID times) and the
 * line sensor's lead come with generated/routes.h; these are the numbers it does not hold. */
#ifndef CONFIG_H
#define CONFIG_H

#include "routes.h"

#define STEP_MS 40u                 /* the control period of the kit and of SimTwo's HiL loop */
#define TURN_WHEEL_MMPS 100         /* each wheel when turning in place: 85 deg/s on a 135 mm track */
#define LINE_KP_MMPS_PER_MM 4       /* P controller: wheel speed change per mm of line position */
#define MOTOR_NO_LOAD_MMPS 900u     /* wheel speed at PWM 255 and 7.4 V, no load [derived] */
#define ACTION_TIMEOUT_STEPS 750u   /* 30 s: an action still running then has lost its line */

/* Steps of one action, rounded to the nearest step. Worked out in 32 bits: int and unsigned
 * are 16 bits on the AVR, where 70 * 1000u would wrap. */
#define STEPS_OF_MS(ms) ((uint16_t)(((uint32_t)(ms) + STEP_MS / 2u) / STEP_MS))
#define SETTLE_STEPS STEPS_OF_MS((uint32_t)ROUTE_SENSOR_AHEAD_MM * 1000u / ROUTE_LINE_SPEED_MMPS)
#define DISTANCE_STEPS(units, mmps) \
    STEPS_OF_MS((uint32_t)(units) * ROUTE_DISTANCE_UNIT_MM * 1000u / (uint32_t)(mmps))
#define MAGNET_STEPS STEPS_OF_MS(ROUTE_MAGNET_MS)
#define READ_STEPS STEPS_OF_MS(ROUTE_READ_MS)

#endif
