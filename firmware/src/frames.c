#include "frames.h"

static bool is_channel(char c)
{
    return (c >= 'G' && c <= 'Z') || (c >= 'g' && c <= 'z');
}

static int8_t hex_digit(char c)
{
    if (c >= '0' && c <= '9') {
        return (int8_t)(c - '0');
    }
    if (c >= 'A' && c <= 'F') {
        return (int8_t)(c - 'A' + 10);
    }
    return -1;
}

bool frame_feed(frame_reader_t *r, char c)
{
    int8_t d;
    if (r->channel != 0 && r->digits == FRAME_DIGITS) {
        r->channel = 0;   /* the frame returned last time */
    }
    if (r->channel == 0) {
        if (is_channel(c)) {
            r->channel = c;
            r->digits = 0;
            r->value = 0;
        } else if (c != ' ' && c != '\n' && c != '\r') {
            r->dropped++;
        }
        return false;
    }
    d = hex_digit(c);
    if (d < 0) {
        r->dropped++;     /* broken off: a new frame may start here */
        r->channel = is_channel(c) ? c : 0;
        r->digits = 0;
        r->value = 0;
        return false;
    }
    r->value = r->value << 4 | (uint32_t)d;
    r->digits++;
    return r->digits == FRAME_DIGITS;
}

void frame_write(char channel, uint32_t value, void (*put)(char))
{
    static const char hex[] = "0123456789ABCDEF";
    int8_t shift;
    put(channel);
    for (shift = 28; shift >= 0; shift -= 4) {
        put(hex[(value >> shift) & 0xFu]);
    }
}
