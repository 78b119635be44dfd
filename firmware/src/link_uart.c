/* The link on the ATmega328P: USART0 at 115200 baud, 8N1 (the kit's HiL serial port). */
#include <avr/io.h>

#include "link.h"

#define BAUD 115200UL

void link_init(void)
{
    UCSR0A = _BV(U2X0);
    UBRR0 = (uint16_t)((F_CPU / (8UL * BAUD)) - 1UL);
    UCSR0B = _BV(RXEN0) | _BV(TXEN0);
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
}

int link_getc(void)
{
    while (!(UCSR0A & _BV(RXC0))) {
    }
    return UDR0;
}

void link_putc(char c)
{
    while (!(UCSR0A & _BV(UDRE0))) {
    }
    UDR0 = (uint8_t)c;
}

void link_flush(void)
{
    while (!(UCSR0A & _BV(UDRE0))) {
    }
}
