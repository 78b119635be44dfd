/* The unmodified AVR image of the HiL firmware in simavr, in lockstep with a simulator: the
 * bytes read on standard input go to the emulated USART0, the AVR runs until it has answered
 * each frame they ended (a frame ends at a zero byte after others, frames.h) and its USART has
 * gone quiet, or until 125 emulated ms have passed without an answer, and each frame it sends
 * goes to standard output as it ends.
 * For lockstep, libsimavr's three defaults are turned off: the banner it prints on standard
 * output when it loads an ELF, the UART flags that make reads sleep and echo to the console,
 * and the sleep callback that waits in wall-clock time.
 *     hil_avr build/avr/hil.elf  */
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <avr_uart.h>
#include <sim_avr.h>
#include <sim_elf.h>

#define MCU "atmega328p"
#define F_CPU_HZ 16000000u
#define BOOT_CYCLES 100000u         /* the image sets its USART up well within this */
#define BYTE_CYCLES 1400u           /* one byte at 115200 baud, 8N1, at 16 MHz */
#define QUIET_CYCLES (3u * BYTE_CYCLES) /* no byte for this long: the USART has gone quiet */
#define CHUNK 32                    /* bytes given to the USART at a time: its FIFO holds 64 */
#define REPLY_CYCLES (F_CPU_HZ / 8u) /* 125 ms: the longest wait for an answer */

static char reply[256];
static size_t reply_len;
static unsigned answers;            /* frames the AVR has sent */
static avr_cycle_count_t last_byte; /* when it sent its last byte */
static avr_t *avr;

static void on_uart_output(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    last_byte = avr->cycle;
    if (reply_len < sizeof reply) {
        reply[reply_len++] = (char)value;
    }
    if ((char)value == 0 && reply_len > 1) {   /* the end of a frame */
        fwrite(reply, 1, reply_len, stdout);
        fflush(stdout);
        reply_len = 0;
        answers++;
    }
}

static void no_sleep(avr_t *avr, avr_cycle_count_t how_long)
{
    (void)avr;
    (void)how_long;
}

static int load_quietly(const char *path, elf_firmware_t *fw)
{
    int out = dup(STDOUT_FILENO), null = open("/dev/null", O_WRONLY), ok;
    fflush(stdout);
    dup2(null, STDOUT_FILENO);
    ok = elf_read_firmware(path, fw);
    fflush(stdout);
    dup2(out, STDOUT_FILENO);
    close(null);
    close(out);
    return ok;
}

/* Run the AVR for `cycles`; with `until`, until it has sent that many frames and gone quiet, or
 * has sent no byte for REPLY_CYCLES. */
static int run_for(avr_cycle_count_t cycles, unsigned until)
{
    avr_cycle_count_t start = avr->cycle, end = start + cycles;
    for (;;) {
        avr_cycle_count_t quiet = avr->cycle - (last_byte > start ? last_byte : start);
        int state;
        if (avr->cycle >= end && (until == 0u || (answers >= until && quiet >= QUIET_CYCLES)
                                  || quiet >= REPLY_CYCLES)) {
            return 1;
        }
        state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed) {
            return 0;
        }
    }
}

int main(int argc, char **argv)
{
    elf_firmware_t fw;
    avr_irq_t *input;
    uint32_t flags = 0;
    unsigned char buf[512];
    ssize_t n;
    unsigned queued = 0, in_frame = 0;
    memset(&fw, 0, sizeof fw);
    if (argc != 2) {
        fprintf(stderr, "usage: %s FIRMWARE.elf\n", argv[0]);
        return 2;
    }
    if (load_quietly(argv[1], &fw) != 0) {
        fprintf(stderr, "%s: cannot read %s\n", argv[0], argv[1]);
        return 2;
    }
    avr = avr_make_mcu_by_name(MCU);
    if (avr == NULL || avr_init(avr) != 0) {
        fprintf(stderr, "%s: simavr has no %s\n", argv[0], MCU);
        return 2;
    }
    fw.frequency = fw.frequency ? fw.frequency : F_CPU_HZ;
    avr_load_firmware(avr, &fw);
    avr->log = LOG_NONE;
    avr->sleep = no_sleep;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~(uint32_t)(AVR_UART_FLAG_POLL_SLEEP | AVR_UART_FLAG_STDIO);
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                            on_uart_output, NULL);
    input = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    if (!run_for(BOOT_CYCLES, 0)) {
        return 1;
    }
    while ((n = read(STDIN_FILENO, buf, sizeof buf)) > 0) {
        ssize_t i;
        unsigned until = answers;   /* and one more for each frame these bytes end */
        for (i = 0; i < n; i++) {
            avr_raise_irq(input, buf[i]);
            until += buf[i] == 0u && in_frame;
            in_frame = buf[i] != 0u;
            if (++queued == CHUNK || i == n - 1) {
                /* let the USART take them in; after the last, wait for the answers */
                if (!run_for(queued * BYTE_CYCLES, i == n - 1 ? until : 0u)) {
                    return 1;
                }
                queued = 0;
            }
        }
    }
    return 0;
}
