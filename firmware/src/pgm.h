/* Reading constant tables: from flash on the AVR, from ordinary memory on the host. */
#ifndef PGM_H
#define PGM_H

#include <stdint.h>

#if defined(__AVR__)
#include <avr/pgmspace.h>
#define PGM_BYTE(p) pgm_read_byte(p)
#define PGM_WORD(p) pgm_read_word(p)
#else
#define PGM_BYTE(p) (*(const uint8_t *)(p))
#define PGM_WORD(p) (*(const uint16_t *)(p))
#endif

#endif
