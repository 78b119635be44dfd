/* Unit tests of the line maths, the table interpreter and the round logic, on the host.
 * Sensor readings are made the way the kit's sensors see a line: each reads the fraction of its
 * 6 mm spot that lies on black. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "frames.h"
#include "interp.h"
#include "line.h"
#include "motor.h"
#include "round.h"
#include "routes.h"

static unsigned passed, failed;

#define CHECK(cond) check((cond), #cond, __LINE__)

static void check(int ok, const char *what, int line)
{
    if (ok) {
        passed++;
    } else {
        failed++;
        printf("unit_tests.c:%d: failed: %s\n", line, what);
    }
}

#define SPOT_DMM 60
#define NO_BRANCH 0
#define BRANCH_LEFT 1
#define BRANCH_RIGHT 2
#define BRANCH_BOTH 3

static int32_t overlap(int32_t a0, int32_t a1, int32_t b0, int32_t b1)
{
    int32_t lo = a0 > b0 ? a0 : b0, hi = a1 < b1 ? a1 : b1;
    return hi > lo ? hi - lo : 0;
}

/* A line whose centre is `centre_dmm` right of the sensor's middle, with branches to a side. */
static void sense(int16_t centre_dmm, int branch, uint16_t out[LINE_SENSORS])
{
    uint8_t i;
    for (i = 0; i < LINE_SENSORS; i++) {
        int32_t x = ((int32_t)i - 2) * LINE_PITCH_DMM;
        int32_t s0 = x - SPOT_DMM / 2, s1 = x + SPOT_DMM / 2;
        int32_t black = overlap(s0, s1, centre_dmm - LINE_HALF_WIDTH_DMM,
                                centre_dmm + LINE_HALF_WIDTH_DMM);
        if (branch & BRANCH_LEFT) {
            black += overlap(s0, s1, -10000, centre_dmm - LINE_HALF_WIDTH_DMM);
        }
        if (branch & BRANCH_RIGHT) {
            black += overlap(s0, s1, centre_dmm + LINE_HALF_WIDTH_DMM, 10000);
        }
        out[i] = (uint16_t)(black * 1023 / SPOT_DMM);
    }
}

static void white(uint16_t out[LINE_SENSORS])
{
    uint8_t i;
    for (i = 0; i < LINE_SENSORS; i++) {
        out[i] = 0;
    }
}

/* Spots of 6 mm at a 16 mm pitch see a 30 mm line in steps: the position is coarse, but it
 * grows with the line's offset and has its sign, which is what the P controller needs. */
static void test_position_grows_with_the_line_offset_in_every_mode(void)
{
    uint16_t s[LINE_SENSORS];
    int16_t centre, dmm, before;
    uint8_t mode;
    for (mode = LINE_CENTRE; mode <= LINE_RIGHT; mode++) {
        before = -32767;
        for (centre = -100; centre <= 100; centre += 10) {
            sense(centre, NO_BRANCH, s);
            CHECK(line_position(s, mode, &dmm));
            CHECK(dmm >= before);
            CHECK(abs(centre) < 20 || (dmm > 0) == (centre > 0));
            CHECK(centre != 0 || abs(dmm) <= 30);
            before = dmm;
        }
    }
    white(s);
    CHECK(!line_position(s, LINE_CENTRE, &dmm));
    CHECK(!line_position(s, LINE_LEFT, &dmm));
}

static void test_an_edge_ignores_a_branch_on_the_other_side(void)
{
    uint16_t s[LINE_SENSORS];
    int16_t centre_est, left_est, right_est;
    sense(0, BRANCH_RIGHT, s);
    line_position(s, LINE_CENTRE, &centre_est);
    line_position(s, LINE_LEFT, &left_est);
    line_position(s, LINE_RIGHT, &right_est);
    CHECK(abs(left_est) <= 40);
    CHECK(centre_est > 60);        /* the centroid is pulled towards the branch */
    CHECK(right_est > centre_est); /* the right edge runs off into it */
}

static void test_a_crossing_is_counted_once_after_three_saturated_samples(void)
{
    uint16_t line[LINE_SENSORS], cross[LINE_SENSORS], tee[LINE_SENSORS];
    crossing_t c = {0};
    int i, counted = 0;
    sense(0, NO_BRANCH, line);
    sense(0, BRANCH_BOTH, cross);
    sense(30, BRANCH_LEFT, tee);
    for (i = 0; i < 20; i++) {
        counted += crossing_update(&c, line);
    }
    CHECK(counted == 0);
    CHECK(!crossing_update(&c, cross));
    CHECK(!crossing_update(&c, cross));
    CHECK(crossing_update(&c, cross));
    for (i = 0; i < 10; i++) {
        counted += crossing_update(&c, cross);
    }
    CHECK(counted == 0);
    CHECK(!crossing_update(&c, line));
    counted = 0;
    for (i = 0; i < 3; i++) {
        counted += crossing_update(&c, tee);   /* a branch to one side is a crossing too */
    }
    CHECK(counted == 1);
    crossing_update(&c, line);
    crossing_update(&c, cross);
    crossing_update(&c, cross);
    CHECK(!crossing_update(&c, line));         /* two samples are a blip, not a crossing */
}

static agv_outputs_t step(interp_t *t, const uint16_t line[LINE_SENSORS], bool touch,
                          uint8_t part)
{
    agv_inputs_t in;
    agv_outputs_t out;
    uint8_t i;
    for (i = 0; i < LINE_SENSORS; i++) {
        in.line[i] = line[i];
    }
    in.touch = touch;
    in.part = part;
    interp_step(t, &in, &out);
    return out;
}

#define OP(op, arg) ((uint8_t)((ROUTE_OP_##op << ROUTE_OP_SHIFT) | (arg)))

static interp_t fresh(const uint8_t *actions, uint16_t length)
{
    interp_t t = {0};
    interp_start(&t, actions, length);
    return t;
}

static void test_follow_stops_over_the_nth_crossing(void)
{
    static const uint8_t table[] = {OP(FOLLOW_CENTRE, 2)};
    interp_t t = fresh(table, sizeof table);
    uint16_t line[LINE_SENSORS], right[LINE_SENSORS], cross[LINE_SENSORS];
    agv_outputs_t out;
    int i, settle = 0;
    sense(0, NO_BRANCH, line);
    sense(50, NO_BRANCH, right);
    sense(0, BRANCH_BOTH, cross);
    out = step(&t, right, false, 0);
    CHECK(out.left_mmps > out.right_mmps);   /* line to the right: steer right */
    CHECK(out.left_mmps > 0 && out.right_mmps > 0);
    for (i = 0; i < 3; i++) {
        step(&t, cross, false, 0);
    }
    CHECK(t.count == 1);
    step(&t, line, false, 0);
    for (i = 0; i < 3; i++) {
        out = step(&t, cross, false, 0);
    }
    CHECK(out.crossings == 2 && t.status == INTERP_RUNNING);
    while (t.status == INTERP_RUNNING && settle < 100) {
        out = step(&t, line, false, 0);
        settle += out.left_mmps > 0;
    }
    CHECK(t.status == INTERP_DONE);
    CHECK(settle == SETTLE_STEPS);           /* on until the axle is over the crossing */
    CHECK(out.left_mmps == 0 && out.right_mmps == 0);
}

static void test_turn_ends_on_the_kth_line_found(void)
{
    static const uint8_t table[] = {OP(TURN_LEFT, 2), OP(TURN_RIGHT, 1)};
    interp_t t = fresh(table, sizeof table);
    uint16_t on[LINE_SENSORS], off[LINE_SENSORS];
    agv_outputs_t out;
    sense(0, NO_BRANCH, on);
    white(off);
    out = step(&t, on, false, 0);              /* still on the line it came along */
    CHECK(out.left_mmps < 0 && out.right_mmps > 0);
    step(&t, off, false, 0);
    step(&t, on, false, 0);                    /* the first line */
    CHECK(t.next == 0 && t.count == 1);
    step(&t, off, false, 0);
    step(&t, on, false, 0);                    /* the second: the turn is over */
    CHECK(t.next == 1);
    out = step(&t, off, false, 0);             /* no line ahead: the turn right starts off it */
    CHECK(out.left_mmps > 0 && out.right_mmps < 0);
    step(&t, on, false, 0);
    CHECK(t.status == INTERP_DONE);
}

/* Distance moves are timed: the steps at the table's speed that cover the distance. */
static uint32_t driven_mm(uint8_t action, int16_t *speed)
{
    const uint8_t table[] = {action};
    interp_t t = fresh(table, sizeof table);
    uint16_t line[LINE_SENSORS];
    agv_outputs_t out;
    int32_t mm = 0;
    sense(0, NO_BRANCH, line);
    *speed = 0;
    while (t.status == INTERP_RUNNING) {
        out = step(&t, line, false, 0);
        CHECK(out.left_mmps == out.right_mmps);
        if (out.left_mmps != 0) {
            *speed = out.left_mmps;
        }
        mm += (int32_t)out.left_mmps * (int32_t)STEP_MS / 1000;
    }
    return (uint32_t)(mm < 0 ? -mm : mm);
}

static void test_back_and_forward_drive_their_distance(void)
{
    int16_t speed;
    uint32_t mm = driven_mm(OP(BACK, 12), &speed);
    CHECK(speed == -ROUTE_BACK_SPEED_MMPS && mm >= 115 && mm <= 130);
    mm = driven_mm(OP(FORWARD, 4), &speed);
    CHECK(speed == ROUTE_LINE_SPEED_MMPS && mm >= 35 && mm <= 45);
}

static void test_a_pick_approaches_reads_and_holds_the_part(void)
{
    static const uint8_t table[] = {OP(APPROACH, 0), OP(READ, 0), OP(MAGNET_ON, 0)};
    static const uint8_t next_table[] = {OP(BACK, 1)};
    interp_t t = fresh(table, sizeof table);
    uint16_t line[LINE_SENSORS];
    agv_outputs_t out;
    int i, asked = 0;
    sense(0, NO_BRANCH, line);
    for (i = 0; i < 10; i++) {
        out = step(&t, line, false, 0);
    }
    CHECK(t.next == 0 && out.left_mmps > 0);
    step(&t, line, true, 0);                  /* the switch touches */
    CHECK(t.next == 1);
    while (t.next == 1) {
        out = step(&t, line, true, asked ? PART_SEMI : PART_MISSING);
        asked = out.read_part;
        CHECK(out.left_mmps == 0);
    }
    CHECK(t.part == PART_SEMI);
    out = step(&t, line, true, 0);
    CHECK(out.magnet);
    while (t.status == INTERP_RUNNING) {
        step(&t, line, true, 0);
    }
    interp_start(&t, next_table, sizeof next_table);
    out = step(&t, line, false, 0);
    CHECK(out.magnet && t.part == PART_SEMI);  /* a new table keeps the part held */
}

static void test_bad_tables_and_lost_lines_stop_with_an_error(void)
{
    static const uint8_t garbage[] = {0xFF};
    static const uint8_t follow[] = {OP(FOLLOW_LEFT, 1)};
    interp_t t = fresh(garbage, sizeof garbage);
    uint16_t none[LINE_SENSORS];
    unsigned i;
    white(none);
    step(&t, none, false, 0);
    CHECK(t.status == INTERP_ERROR);
    t = fresh(follow, sizeof follow);
    for (i = 0; i < ACTION_TIMEOUT_STEPS + 1u; i++) {
        step(&t, none, false, 0);
    }
    CHECK(t.status == INTERP_ERROR);
}

static uint8_t kind(uint8_t place)
{
    return route_place_kind[place];
}

/* Follow the round's choices, arriving instantly, with the given parts in slots 1-4. */
static void test_the_round_takes_each_part_where_its_type_goes(void)
{
    static const uint8_t parts[ROUTE_INCOMING_COUNT] = {PART_PROCESSED, PART_SEMI, PART_RAW,
                                                        PART_MISSING};
    uint8_t expect_kinds[] = {ROUTE_KIND_INCOMING, ROUTE_KIND_OUTGOING, ROUTE_KIND_INCOMING,
                              ROUTE_KIND_MACHINE_INPUT, ROUTE_KIND_MACHINE_OUTPUT,
                              ROUTE_KIND_OUTGOING, ROUTE_KIND_INCOMING,
                              ROUTE_KIND_MACHINE_INPUT, ROUTE_KIND_MACHINE_OUTPUT,
                              ROUTE_KIND_MACHINE_INPUT, ROUTE_KIND_MACHINE_OUTPUT,
                              ROUTE_KIND_OUTGOING, ROUTE_KIND_INCOMING};
    uint8_t takes[] = {0, 0, 0, PART_SEMI, 0, 0, 0, PART_RAW, 0, PART_SEMI, 0, 0, 0};
    agv_t agv;
    uint8_t n = 0, to, outgoing = 0;
    agv_init(&agv);
    while ((to = round_next_place(&agv)) != ROUTE_NO_PLACE && n < sizeof expect_kinds) {
        CHECK(route_find(agv.here, to) != ROUTE_NONE);
        CHECK(kind(to) == expect_kinds[n]);
        if (takes[n]) {
            CHECK(route_place_part[to] == takes[n]);
        }
        if (kind(to) == ROUTE_KIND_OUTGOING) {
            CHECK(to == route_outgoing[outgoing++]);
        }
        if (kind(to) == ROUTE_KIND_INCOMING) {
            CHECK(to == route_incoming[agv.slot]);
            agv.drive.part = parts[agv.slot];
        }
        agv.here = to;
        n++;
    }
    CHECK(n == sizeof expect_kinds);
    CHECK(to == ROUTE_NO_PLACE && agv.delivered == 3);
}

static void test_every_table_has_a_route_from_the_start_to_each_slot(void)
{
    uint8_t k;
    for (k = 0; k < ROUTE_INCOMING_COUNT; k++) {
        CHECK(route_find(0, route_incoming[k]) != ROUTE_NONE);
    }
    CHECK(route_offset[ROUTE_COUNT] == ROUTE_ACTION_BYTES);
}

static char written[16];
static unsigned written_len;

static void put(char c)
{
    written[written_len++] = c;
}

/* Feed a string; the number of frames it completes, the last one left in the reader. */
static unsigned feed(frame_reader_t *r, const char *text)
{
    unsigned frames = 0;
    while (*text) {
        frames += frame_feed(r, *text++);
    }
    return frames;
}

static void test_frames_are_a_channel_letter_and_eight_hex_digits(void)
{
    frame_reader_t r = {0, 0, 0, 0};
    written_len = 0;
    frame_write('M', (uint32_t)-200, put);
    CHECK(written_len == 9 && memcmp(written, "MFFFFFF38", 9) == 0);
    CHECK(feed(&r, "G0000002A") == 1 && r.channel == 'G' && r.value == 42u && r.dropped == 0);
    CHECK(feed(&r, "\r\nI00000001 t00000003") == 2 && r.channel == 't' && r.value == 3u);
    CHECK(r.dropped == 0);
}

static void test_garbled_and_truncated_frames_are_dropped_and_counted(void)
{
    frame_reader_t r = {0, 0, 0, 0};
    CHECK(feed(&r, "#") == 0 && r.dropped == 1);              /* not a channel */
    CHECK(feed(&r, "I0000") == 0);
    CHECK(feed(&r, "G00000005") == 1 && r.dropped == 2);      /* I broken off by G */
    CHECK(r.channel == 'G' && r.value == 5u);
    CHECK(feed(&r, "I0a") == 0 && r.dropped == 3);            /* lower-case is not hex */
    CHECK(feed(&r, "A") == 0 && r.dropped == 4);              /* A-F are digits, not channels */
    CHECK(feed(&r, "\nG00000006") == 1 && r.value == 6u && r.dropped == 4);
}

static void test_a_wheel_speed_is_a_signed_pwm_duty(void)
{
    CHECK(motor_pwm(0) == 0);
    CHECK(motor_pwm(200) == 56 && motor_pwm(-200) == -56);
    CHECK(motor_pwm(900) == 255 && motor_pwm(-2000) == -255);
}

int main(void)
{
    test_position_grows_with_the_line_offset_in_every_mode();
    test_an_edge_ignores_a_branch_on_the_other_side();
    test_a_crossing_is_counted_once_after_three_saturated_samples();
    test_follow_stops_over_the_nth_crossing();
    test_turn_ends_on_the_kth_line_found();
    test_back_and_forward_drive_their_distance();
    test_a_pick_approaches_reads_and_holds_the_part();
    test_bad_tables_and_lost_lines_stop_with_an_error();
    test_the_round_takes_each_part_where_its_type_goes();
    test_every_table_has_a_route_from_the_start_to_each_slot();
    test_frames_are_a_channel_letter_and_eight_hex_digits();
    test_garbled_and_truncated_frames_are_dropped_and_counted();
    test_a_wheel_speed_is_a_signed_pwm_duty();
    printf("%u passed, %u failed\n", passed, failed);
    return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
