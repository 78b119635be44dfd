#include "motor.h"

#include "config.h"

int16_t motor_pwm(int16_t mmps)
{
    uint32_t speed = (uint32_t)(mmps < 0 ? -(int32_t)mmps : mmps);
    uint32_t pwm = speed * 255u / MOTOR_NO_LOAD_MMPS;
    int16_t duty = (int16_t)(pwm > 255u ? 255u : pwm);
    return mmps < 0 ? (int16_t)-duty : duty;
}
