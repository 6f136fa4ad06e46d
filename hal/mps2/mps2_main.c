/* mps2_main.c - the controller board: the firmware on the mps2-an385's Cortex-M3.
 *
 * The same firmware/ as the host build, over the same HAL (hal/hal_sim.c),
 * whose CAN port is the UART carrying SLCAN lines (mps2_port.c). Two modes
 * (docs/mcu.md):
 *   paced     from reset: SysTick at 1 kHz ("#rN": N Hz) runs the ticks on qemu's clock;
 *             lateness and missed ticks are measured as the host's firmware
 *             node measures them;
 *   lockstep  from the host's "#i" on: the host runs each tick ("#t") after
 *             it has sent that tick's frames, and the board answers with its
 *             frames and "#e" (the processor clocks the tick took, the state),
 *             so that the emulated board computes exactly what the host build
 *             does, whatever qemu's timing.
 * The UART interrupt turns the bytes into lines as they come: frames go to
 * the port's queue for hal_sim_tick(), a rejected line is counted (its BELL
 * owed), a command goes to a small queue; this loop answers the commands and
 * the BELLs, and runs the ticks. Nothing blocks in the interrupt. */
#include <stdbool.h>             /* bool */
#include <stddef.h>              /* size_t */
#include <stdint.h>              /* uint32_t */
#include "firmware/controller.h" /* ctl_init, ctl_tick, ctl_view */
#include "firmware/params.h"     /* param_set_default, param_table */
#include "hal/hal_sim.h"         /* hal_sim_attach, hal_sim_tick, hal_sim_stats */
#include "hal/slcan.h"           /* slcan_reader_t, slcan_decode */
#include "mps2_board.h"          /* board_main, mps2_stack_* */
#include "mps2_lateness.h"       /* mps2_lateness_t */
#include "mps2_port.h"           /* mps2_port, mps2_port_push */
#include "mps2_regs.h"           /* MPS2_CPU_HZ */
#include "mps2_semihost.h"       /* semihost_exit */
#include "mps2_tick.h"           /* mps2_tick_* */
#include "mps2_uart.h"           /* mps2_uart_* */

/* The sensor timeout a paced board boots with: the host's separate firmware
 * node's (cli_nodes.c), above a host's scheduling stalls; lockstep restores
 * the table's default, as the lockstep host run has it. */
#define PACED_SENSOR_TIMEOUT_MS 100

/* Commands waiting for the loop; longer ones than CMD_TEXT are nobody's. */
#define CMD_QUEUE_LEN 4U /* a power of two */
#define CMD_TEXT 15U
typedef struct {
    char text[CMD_TEXT + 1];
    uint8_t len; /* CMD_TEXT + 1: too long */
} board_cmd_t;

typedef struct {
    bool lockstep;
    /* filled by the receive interrupt */
    slcan_reader_t reader;
    slcan_line_stats_t lines;
    board_cmd_t cmd[CMD_QUEUE_LEN];
    volatile uint32_t cmd_head, cmd_tail; /* free-running: the interrupt moves tail */
    volatile uint32_t bells_owed;         /* rejected lines not answered yet */
    uint32_t bells_paid;
    uint32_t cmd_dropped;                 /* commands lost: the queue was full */
    /* the loop's */
    uint32_t ticks;
    uint32_t missed_ticks;
    mps2_lateness_t lateness;
    uint32_t tick_clocks_max; /* the longest tick, processor clocks */
    uint32_t rate_hz;         /* paced: ticks per second */
    uint32_t sensor_late;     /* ticks begun before the last SYNC's SENSOR came */
} board_t;

static board_t board;

static void put(const char *text)
{
    size_t n = 0;
    while (text[n])
        n++;
    mps2_uart_write(text, n);
}

/* Decimal digits of v into out (12 bytes), NUL-terminated. */
static char *decimal(char *out, uint32_t v)
{
    char tmp[11];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + v % 10U);
        v /= 10U;
    } while (v);
    int i = 0;
    while (n)
        out[i++] = tmp[--n];
    out[i] = '\0';
    return out;
}

static void hex(char *out, uint32_t v, int digits)
{
    static const char d[16] = "0123456789ABCDEF";
    for (int i = digits - 1; i >= 0; i--, v >>= 4)
        out[i] = d[v & 0xFU];
}

static void power_on(uint32_t sensor_timeout_ms)
{
    (void)param_set_default(PARAM_SENSOR_TIMEOUT_MS, (int32_t)sensor_timeout_ms);
    mps2_port_clear();
    hal_sim_attach(mps2_port());
    ctl_init();
}

/* One tick of the firmware; the processor clocks it took, and of those the
 * ones spent writing its frames as SLCAN text (*line_clocks: what a board
 * with a CAN controller would not spend). */
static uint32_t run_tick(uint32_t *line_clocks)
{
    if (mps2_port_awaiting_sensor())
        board.sensor_late++;
    const uint32_t line0 = mps2_port_stats()->tx_clocks;
    const uint32_t t0 = mps2_tick_counter();
    hal_sim_tick();
    ctl_tick();
    const uint32_t clocks = mps2_tick_clocks(t0, mps2_tick_counter());
    *line_clocks = mps2_port_stats()->tx_clocks - line0;
    board.ticks++;
    if (clocks > board.tick_clocks_max)
        board.tick_clocks_max = clocks;
    return clocks;
}

/* ---- the board's figures: "#v NAME VALUE" lines ------------------------------ */
static void emit(const char *name, uint32_t value)
{
    char num[12];
    put("#v ");
    put(name);
    put(" ");
    put(decimal(num, value));
    put("\r");
}

static void figures(void)
{
    const hal_sim_stats_t *hs = hal_sim_stats();
    const ctl_view_t *v = ctl_view();
    emit("ticks", board.ticks);
    emit("lockstep", board.lockstep);
    emit("tick_rate_hz", board.lockstep ? 0 : board.rate_hz);
    emit("tick_lateness_p50_us", mps2_lateness_percentile_us(&board.lateness, 50));
    emit("tick_lateness_p99_us", mps2_lateness_percentile_us(&board.lateness, 99));
    emit("tick_lateness_max_us", board.lateness.max_us);
    emit("missed_ticks", board.missed_ticks);
    emit("tick_clocks_max", board.tick_clocks_max);
    emit("slcan_frames", board.lines.frames);
    emit("slcan_rejected", slcan_rejected(&board.lines, &board.reader.stats));
    emit("slcan_bad_hex", board.lines.bad_hex);
    emit("slcan_bad_length", board.lines.bad_length);
    emit("slcan_bad_dlc", board.lines.bad_dlc);
    emit("slcan_bad_id", board.lines.bad_id);
    emit("slcan_overlong", board.reader.stats.overlong);
    emit("slcan_commands", board.lines.commands);
    emit("uart_rx_dropped", mps2_uart_stats()->rx_dropped);
    emit("commands_dropped", board.cmd_dropped);
    emit("port_queue_overruns", mps2_port_stats()->queue_overruns);
    emit("hal_fifo_overruns", hs->fifo_overruns);
    emit("sensor_seq_gaps", hs->seq_gaps);
    emit("sensor_late", board.sensor_late);
    emit("samples_overwritten", hs->samples_overwritten);
    emit("stack_high_water_bytes", mps2_stack_high_water());
    emit("stack_bytes", mps2_stack_size());
    emit("state", v->state);
    emit("fault_code", v->fault_code);
}

/* ---- commands ------------------------------------------------------------------ */
/* "#e" CCCCCC LLLLLL SS: the tick's clocks, those spent on SLCAN lines, the state. */
static void end_of_tick(uint32_t clocks, uint32_t line_clocks)
{
    char line[18] = "#e";
    hex(line + 2, clocks > 0xFFFFFFU ? 0xFFFFFFU : clocks, 6);
    hex(line + 8, line_clocks > 0xFFFFFFU ? 0xFFFFFFU : line_clocks, 6);
    hex(line + 14, ctl_view()->state, 2);
    line[16] = '\r';
    mps2_uart_write(line, 17);
}

/* "#rN": pace at N ticks per second (decimal, 1..1000); true when taken. */
static bool set_rate(const char *line, uint32_t len)
{
    uint32_t hz = 0;
    for (uint32_t i = 2; i < len; i++) {
        if (line[i] < '0' || line[i] > '9' || hz > MPS2_TICK_HZ)
            return false;
        hz = hz * 10U + (uint32_t)(line[i] - '0');
    }
    if (len < 3 || hz < 1U || hz > MPS2_TICK_HZ || board.lockstep)
        return false;
    mps2_tick_paced(hz);
    board.rate_hz = hz;
    return true;
}

static void board_command(const char *line, uint32_t len)
{
    if (line[0] == '#' && len == 3 && line[1] == 'o' && (line[2] == '0' || line[2] == '1')) {
        hal_sim_set_bus_off(line[2] == '1'); /* the lockstep runner's injected bus-off */
        put("\r");
        return;
    }
    if (line[0] == '#' && len > 2 && line[1] == 'r') {
        put(set_rate(line, len) ? "\r" : "\a");
        return;
    }
    if (line[0] == '#' && len == 2) {
        switch (line[1]) {
        case 'i': /* lockstep from here on: "#b", then what power-on sends, then "#e" */
            board.lockstep = true;
            mps2_tick_free();
            put("#b\r"); /* what came before was the paced board's */
            power_on((uint32_t)param_table[PARAM_SENSOR_TIMEOUT_MS].def);
            board.ticks = 0;
            board.tick_clocks_max = 0;
            end_of_tick(0, 0);
            return;
        case 't':
            if (board.lockstep) {
                uint32_t line_clocks;
                uint32_t clocks = run_tick(&line_clocks);
                end_of_tick(clocks, line_clocks);
                return;
            }
            break;
        case 's':
            figures();
            put("#z\r");
            return;
        case 'q': /* the end of the emulation, status 0 */
            semihost_exit(0);
        default:
            break;
        }
        put("\a");
        return;
    }
    /* Lawicel's adapter commands: the bus is always open at its one bit
     * rate, so opening, closing and rate settings are acknowledged and change
     * nothing; the version and serial number queries get an answer. */
    switch (line[0]) {
    case 'O': case 'C': case 'L': case 'S': case 's': case 'Z': case 'M': case 'm': case 'W': case 'X': case 'Q':
        put("\r");
        return;
    case 'V': put("V1013\r"); return;
    case 'v': put("v1013\r"); return;
    case 'N': put("NTNS1\r"); return;
    case 'F': put("F00\r"); return;
    default: put("\a"); return;
    }
}

/* The receive interrupt, once per byte. */
static void on_byte(uint8_t byte)
{
    if (!slcan_reader_push(&board.reader, byte))
        return;
    const char *line = board.reader.line;
    const uint32_t len = board.reader.len;
    struct can_frame frame;
    const slcan_status_t st = slcan_decode(line, len, &frame);
    slcan_line_stats_add(&board.lines, st);
    if (st == SLCAN_OK) {
        (void)mps2_port_push(&frame);
    } else if (st == SLCAN_COMMAND) {
        if (board.cmd_tail - board.cmd_head >= CMD_QUEUE_LEN) {
            board.cmd_dropped++;
            return;
        }
        board_cmd_t *c = &board.cmd[board.cmd_tail % CMD_QUEUE_LEN];
        c->len = (uint8_t)(len > CMD_TEXT ? CMD_TEXT + 1U : len);
        for (uint32_t i = 0; i < len && i < CMD_TEXT; i++)
            c->text[i] = line[i];
        c->text[len < CMD_TEXT ? len : CMD_TEXT] = '\0';
        board.cmd_tail++;
    } else {
        board.bells_owed++; /* Lawicel's "error", answered from the loop */
    }
}

/* The commands and BELLs that came, in the loop. */
static void serve_line(void)
{
    while (board.bells_paid != board.bells_owed) {
        put("\a");
        board.bells_paid++;
    }
    while (board.cmd_head != board.cmd_tail) {
        board_cmd_t *c = &board.cmd[board.cmd_head % CMD_QUEUE_LEN];
        if (c->len > CMD_TEXT)
            put("\a");
        else
            board_command(c->text, c->len);
        board.cmd_head++;
    }
}

/* Sleep until an interrupt (a byte, a SysTick), unless one has come already:
 * WFI wakes on a pending interrupt even with interrupts masked. */
static void idle(void)
{
    __asm__ volatile("cpsid i" ::: "memory");
    if (board.cmd_head == board.cmd_tail && board.bells_paid == board.bells_owed)
        __asm__ volatile("wfi");
    __asm__ volatile("cpsie i" ::: "memory");
}

void board_main(void)
{
    slcan_reader_init(&board.reader);
    mps2_lateness_init(&board.lateness);
    board.rate_hz = MPS2_TICK_HZ;
    mps2_uart_init(on_byte);
    power_on(PACED_SENSOR_TIMEOUT_MS);
    mps2_tick_paced(MPS2_TICK_HZ);
    for (;;) {
        serve_line();
        if (!board.lockstep) {
            uint32_t late_clocks;
            const uint32_t due = mps2_tick_take(&late_clocks);
            if (due > 0) {
                /* Whole periods late: those deadlines are skipped, never run in a burst. */
                board.missed_ticks += due - 1U;
                mps2_lateness_add(&board.lateness,
                                  (due - 1U) * mps2_tick_period_us() + late_clocks / (MPS2_CPU_HZ / 1000000U));
                uint32_t line_clocks;
                (void)run_tick(&line_clocks);
                continue;
            }
        }
        idle();
    }
}
