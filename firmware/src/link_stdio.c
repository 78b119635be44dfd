/* The link on this machine: standard input and output, so a simulator can run the firmware in
 * lockstep through a pair of pipes. */
#include <stdio.h>

#include "link.h"

void link_init(void)
{
}

int link_getc(void)
{
    int c = getchar();
    return c == EOF ? -1 : c;
}

void link_putc(char c)
{
    putchar(c);
}

void link_flush(void)
{
    fflush(stdout);
}
