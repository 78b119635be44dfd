/* The kit's hardware-in-the-loop frames: a channel letter ('G'-'Z' or 'g'-'z') and 8 upper-case
 * hex digits, a 32-bit value. Whitespace between frames is allowed; a frame broken off by any
 * other character is dropped and counted, so a garbled byte costs one frame, never the link. */
#ifndef FRAMES_H
#define FRAMES_H

#include <stdbool.h>
#include <stdint.h>

#define FRAME_DIGITS 8u

typedef struct {
    char channel;      /* the frame being read, 0 between frames */
    uint8_t digits;    /* hex digits read so far */
    uint32_t value;
    uint16_t dropped;  /* malformed or truncated frames */
} frame_reader_t;

/* Feed one received character; true when it completes a frame, found in r->channel and
 * r->value until the next call. */
bool frame_feed(frame_reader_t *r, char c);

/* Write one frame through `put`. */
void frame_write(char channel, uint32_t value, void (*put)(char));

#endif
