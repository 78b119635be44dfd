#include "frames.h"

uint16_t frame_crc(const uint8_t *data, uint8_t len)
{
    uint16_t crc = 0xFFFFu;
    uint8_t bit;
    while (len--) {
        crc ^= (uint16_t)(*data++) << 8;
        for (bit = 0; bit < 8u; bit++) {
            crc = (crc & 0x8000u) ? (uint16_t)(crc << 1 ^ 0x1021u) : (uint16_t)(crc << 1);
        }
    }
    return crc;
}

/* COBS-decode `n` bytes in place; the decoded length, or 0 when they are no COBS. */
static uint8_t cobs_decode(uint8_t *buf, uint8_t n)
{
    uint8_t in = 0, out = 0;
    while (in < n) {
        uint8_t code = buf[in], k;
        if (code == 0u || code > n - in) {
            return 0;
        }
        for (k = 1; k < code; k++) {
            buf[out++] = buf[in + k];
        }
        in = (uint8_t)(in + code);
        if (in < n && code < 0xFFu) {
            buf[out++] = 0;
        }
    }
    return out;
}

static uint8_t dropped(frame_reader_t *r)
{
    r->dropped++;
    return FRAME_BAD;
}

uint8_t frame_feed(frame_reader_t *r, uint8_t byte)
{
    uint8_t n;
    if (byte != FRAME_DELIMITER) {
        if (r->len == FRAME_RX_ENCODED) {
            /* longer than any frame: it lost its end, and so does each frame's length more
             * before the next delimiter (a frame whose start was garbled too) */
            r->skipping = true;
            r->len = 0;
            return dropped(r);
        }
        if (!r->skipping) {
            r->buf[r->len] = byte;
        }
        r->len++;
        return FRAME_NONE;
    }
    n = r->len;
    r->len = 0;
    if (r->skipping || n == 0u) {   /* the end of a frame counted already, or between frames */
        r->skipping = false;
        return FRAME_NONE;
    }
    if (n != FRAME_RX_ENCODED || cobs_decode(r->buf, n) != n - 1u) {
        return dropped(r);
    }
    n = (uint8_t)(n - 1u - FRAME_CRC);
    if (frame_crc(r->buf, n) != ((uint16_t)r->buf[n] << 8 | r->buf[n + 1u])
        || r->buf[0] != FRAME_VERSION) {
        return dropped(r);
    }
    return FRAME_OK;
}

void frame_write(uint8_t kind, uint8_t sequence, const uint8_t *payload, uint8_t len,
                 void (*put)(char))
{
    uint8_t body[FRAME_BODY_MAX], n = 0, start = 0, i;
    uint16_t crc;
    body[n++] = FRAME_VERSION;
    body[n++] = kind;
    body[n++] = sequence;
    for (i = 0; i < len; i++) {
        body[n++] = payload[i];
    }
    crc = frame_crc(body, n);
    body[n++] = (uint8_t)(crc >> 8);
    body[n++] = (uint8_t)crc;
    put((char)FRAME_DELIMITER);
    /* COBS: each block is the distance to the next zero, then the bytes before it */
    while (start <= n) {
        uint8_t end = start;
        while (end < n && body[end] != 0u) {
            end++;
        }
        put((char)(end - start + 1u));
        for (i = start; i < end; i++) {
            put((char)body[i]);
        }
        start = (uint8_t)(end + 1u);
    }
    put((char)FRAME_DELIMITER);
}
