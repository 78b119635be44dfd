/* A byte stream to the simulator in the loop: the host's standard input and output
 * (link_stdio.c) or the ATmega328P's UART (link_uart.c). */
#ifndef LINK_H
#define LINK_H

void link_init(void);

/* The next byte received, waiting for it; -1 when the stream has ended. */
int link_getc(void);

void link_putc(char c);

/* Send what link_putc has buffered. */
void link_flush(void);

#endif
