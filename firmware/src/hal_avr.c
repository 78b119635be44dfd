/* The kit robot's hardware on an ATmega328P at 16 MHz, wired as in the thesis' Table 3.3:
 * IR1..IR5 on A4..A0, TB6612 motor driver (left: PWMA 9, AIN1 6, AIN2 5; right: PWMB 10,
 * BIN1 4, BIN2 3), electromagnet on 2, microswitch on 11 (to ground, shared with the RFID
 * reader's MOSI through 1 kOhm). */
#include <avr/interrupt.h>
#include <avr/io.h>

#include "config.h"
#include "hal.h"
#include "motor.h"

#define TICK_MS 2u   /* Timer2 compare period */

static volatile uint8_t ticks;
static uint8_t next_step;

ISR(TIMER2_COMPA_vect)
{
    ticks++;
}

void hal_init(void)
{
    DDRD |= _BV(PD2) | _BV(PD3) | _BV(PD4) | _BV(PD5) | _BV(PD6);   /* magnet, motor directions */
    DDRB |= _BV(PB1) | _BV(PB2);                                   /* PWMA, PWMB */
    DDRB &= (uint8_t)~_BV(PB3);                                    /* microswitch */
    PORTB |= _BV(PB3);                                             /* its pull-up */
    /* Timer1: 8-bit fast PWM on OC1A/OC1B, clock / 64 (976 Hz) */
    TCCR1A = _BV(COM1A1) | _BV(COM1B1) | _BV(WGM10);
    TCCR1B = _BV(WGM12) | _BV(CS11) | _BV(CS10);
    /* Timer2: compare match every 2 ms (16 MHz / 128 / 250) */
    TCCR2A = _BV(WGM21);
    TCCR2B = _BV(CS22) | _BV(CS20);
    OCR2A = 249;
    TIMSK2 = _BV(OCIE2A);
    /* ADC: AVcc reference, clock / 128 */
    ADMUX = _BV(REFS0);
    ADCSRA = _BV(ADEN) | _BV(ADPS2) | _BV(ADPS1) | _BV(ADPS0);
    sei();
}

static uint16_t adc_read(uint8_t channel)
{
    ADMUX = (uint8_t)(_BV(REFS0) | channel);
    ADCSRA |= _BV(ADSC);
    while (ADCSRA & _BV(ADSC)) {
    }
    return ADC;
}

bool hal_read_inputs(agv_inputs_t *in, bool read_part)
{
    uint8_t i;
    for (i = 0; i < LINE_SENSORS; i++) {
        /* IR1 is on A4 ... IR5 on A0; the white floor reflects more and reads higher */
        in->line[i] = (uint16_t)(1023u - adc_read((uint8_t)(4u - i)));
    }
    in->touch = (PINB & _BV(PB3)) == 0;
    /* The RC522 driver is not part of this build: a tag asked for reads as unknown. */
    in->part = read_part ? PART_UNKNOWN : PART_MISSING;
    return true;
}

static uint8_t pwm_of(int16_t mmps)
{
    int16_t duty = motor_pwm(mmps);
    return (uint8_t)(duty < 0 ? -duty : duty);
}

void hal_write_outputs(const agv_outputs_t *out)
{
    uint8_t dir = PORTD & (uint8_t)~(_BV(PD2) | _BV(PD3) | _BV(PD4) | _BV(PD5) | _BV(PD6));
    if (out->left_mmps > 0) {
        dir |= _BV(PD6);
    } else if (out->left_mmps < 0) {
        dir |= _BV(PD5);
    }
    if (out->right_mmps > 0) {
        dir |= _BV(PD4);
    } else if (out->right_mmps < 0) {
        dir |= _BV(PD3);
    }
    if (out->magnet) {
        dir |= _BV(PD2);
    }
    PORTD = dir;
    OCR1A = pwm_of(out->left_mmps);
    OCR1B = pwm_of(out->right_mmps);
}

void hal_wait_step(void)
{
    next_step = (uint8_t)(next_step + STEP_MS / TICK_MS);
    while ((int8_t)(ticks - next_step) < 0) {
    }
}
