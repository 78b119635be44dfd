/* The kit's motors have no encoders: a wheel speed is set as a PWM duty, scaled on the motor's
 * no-load speed. */
#ifndef MOTOR_H
#define MOTOR_H

#include <stdint.h>

/* The signed PWM duty (-255..255) for a wheel speed in mm/s. */
int16_t motor_pwm(int16_t mmps);

#endif
