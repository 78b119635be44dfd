/* The HiL frames, format version 2. A frame is a body, its CRC-16 and COBS around both:
 *     0x00  COBS(version, kind, sequence, payload..., CRC hi, CRC lo)  0x00
 * COBS leaves no zero byte inside a frame, so 0x00 is where every frame starts and ends and a
 * receiver that lost its place finds it again at the next one. The CRC is CRC-16/CCITT-FALSE
 * (polynomial 0x1021, initial value 0xFFFF) over version, kind, sequence and payload. Every
 * frame one side receives has one length, so a delimiter garbled into data shows at the next
 * byte. A frame of another length, with a bad CRC or of another version is dropped and
 * counted, never used. */
#ifndef FRAMES_H
#define FRAMES_H

#include <stdbool.h>
#include <stdint.h>

#define FRAME_VERSION 2u
#define FRAME_DELIMITER 0u

#define FRAME_KIND_INPUTS 'I'     /* simulator -> firmware: one step's inputs */
#define FRAME_KIND_OUTPUTS 'O'    /* firmware -> simulator: that step's outputs */
#define FRAME_KIND_ASK_AGAIN 'N'  /* firmware -> simulator: a frame was lost, send it again */

#define FRAME_HEADER 3u           /* version, kind, sequence */
#define FRAME_CRC 2u
#define FRAME_INPUTS_PAYLOAD 7u   /* IR1..IR5, touch, tag */
#define FRAME_OUTPUTS_PAYLOAD 11u /* left, right PWM (2 each), magnet, crossings, state, route,
                                     action, frames dropped (2) */
#define FRAME_BODY_MAX (FRAME_HEADER + FRAME_OUTPUTS_PAYLOAD + FRAME_CRC)
/* the frames this firmware receives, COBS-encoded: one byte longer than body and CRC */
#define FRAME_RX_ENCODED (FRAME_HEADER + FRAME_INPUTS_PAYLOAD + FRAME_CRC + 1u)

#define FRAME_NONE 0u   /* no frame ended at this byte */
#define FRAME_OK 1u     /* a good frame: frame_kind, frame_sequence, frame_payload */
#define FRAME_BAD 2u    /* a frame was dropped (and counted) */

typedef struct {
    uint8_t buf[FRAME_RX_ENCODED];  /* the frame being received; decoded in place */
    uint8_t len;                    /* bytes since the last delimiter (or the last drop) */
    bool skipping;                  /* an overlong frame: wait for the next delimiter */
    uint16_t dropped;               /* frames dropped so far */
} frame_reader_t;

uint16_t frame_crc(const uint8_t *data, uint8_t len);

/* Feed one received byte: FRAME_OK when it ends a good frame (read it before the next call),
 * FRAME_BAD when it shows a frame was lost. */
uint8_t frame_feed(frame_reader_t *r, uint8_t byte);

#define frame_kind(r) ((r)->buf[1])
#define frame_sequence(r) ((r)->buf[2])
#define frame_payload(r) ((r)->buf + FRAME_HEADER)

/* Write one frame of `len` payload bytes (at most FRAME_OUTPUTS_PAYLOAD) through `put`. */
void frame_write(uint8_t kind, uint8_t sequence, const uint8_t *payload, uint8_t len,
                 void (*put)(char));

#endif
