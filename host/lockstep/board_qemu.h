/* board_qemu.h - the controller on the emulated board (hal/mps2/ under
 * qemu-system-arm), stepped in lockstep from the host (docs/mcu.md).
 *
 * qemu runs as a child with the board's UART on its stdio (two pipes) and a
 * deterministic clock (-icount shift=0,sleep=off: one instruction, one
 * nanosecond). Each tick the host sends the frames that came for the
 * controller since the last one, then "#t" (after "#i", power-on); the board runs hal_sim_tick() and
 * ctl_tick() and answers with the frames it sent and "#e" (the processor
 * clocks the tick took, the state), and those frames go onto the bus in the
 * order the board sent them. So the board sees what the host-built firmware
 * would see, tick for tick, and the run gives the same files. */
#ifndef BOARD_QEMU_H
#define BOARD_QEMU_H

#include <stdbool.h>       /* bool */
#include <stddef.h>        /* size_t */
#include <stdint.h>        /* uint32_t, uint64_t */
#include <sys/types.h>     /* pid_t */
#include "hal/can_port.h"  /* can_port_t */
#include "hal/can_slcan.h" /* can_slcan_t */

/* Instructions per processor clock under -icount shift=0: the AN385's 25 MHz
 * clock ticks every 40 ns, one instruction per ns. */
#define BOARD_QEMU_INSN_PER_CLOCK 40U
/* The board's receive queue (hal/mps2/mps2_port.h): no tick may bring more. */
#define BOARD_QEMU_FRAMES_PER_TICK 16U
#define BOARD_QEMU_FIGURES 32U
#define BOARD_QEMU_NOISE_LINES 6U

typedef struct {
    char name[32];
    uint32_t value;
} board_figure_t;

typedef struct {
    pid_t pid;
    int to_board, from_board; /* our ends of the pipes */
    can_slcan_t line;
    /* the answer being read */
    bool began;               /* "#b": lockstep has begun, frames count from here */
    bool bus_off;             /* the board's hal_sim is off the bus (injected) */
    bool end_of_tick;
    uint32_t tick_clocks;
    uint32_t tick_line_clocks; /* of tick_clocks, those spent writing SLCAN lines */
    uint8_t tick_state;
    bool figures_done;
    board_figure_t figures[BOARD_QEMU_FIGURES];
    size_t nfigures;
    /* what the ticks cost */
    uint64_t ticks;
    uint64_t clocks_sum;
    uint64_t line_clocks_sum;
    uint32_t clocks_max;
    uint32_t worst_line_clocks;
    uint64_t worst_tick;      /* the tick (from 1) that took clocks_max */
    uint8_t worst_state;      /* the controller's state after it */
    uint32_t frames_in_max;   /* the most frames sent to the board for one tick */
    uint32_t bells;           /* lines the board refused */
    char error[256];          /* why the board stopped answering, "" while it answers */
    /* A test's knob: TENSILE_QEMU_NOISE=N sends BOARD_QEMU_NOISE_LINES
     * corrupted lines before every N-th tick's frames. */
    uint32_t noise_every;
    uint32_t noise_lines;     /* corrupted lines sent */
} board_qemu_t;

/* Start qemu with the board's ELF; 0, or -1 with a message in err. */
int board_qemu_start(board_qemu_t *b, const char *elf, char *err, size_t err_len);
/* Power on (the board's "#i": lockstep from here, the firmware initialised);
 * its frames go onto bus. 0, or -1 with b->error. */
int board_qemu_power_on(board_qemu_t *b, can_port_t *bus);
/* One tick: the frames waiting on bus to the board, "#t", the board's frames
 * onto bus; bus_off: the runner's injected bus-off, passed to the board's
 * hal_sim ("#o1", "#o0") when it changes. 0, or -1 with b->error. */
int board_qemu_tick(board_qemu_t *b, can_port_t *bus, bool bus_off);
/* A board already running on a serial line (rfd, wfd: qemu's pty or socket,
 * a real board's adapter): no qemu started, every frame from it counts. For
 * the gateway, which relays its frames itself and reads its figures. */
void board_qemu_attach(board_qemu_t *b, int rfd, int wfd, const char *name);
/* The board's own figures ("#s": ticks, lateness, SLCAN counters, stack
 * high-water...); the frames that come meanwhile go onto bus (NULL: dropped).
 * 0, or -1 with b->error. */
int board_qemu_read_figures(board_qemu_t *b, can_port_t *bus);
/* A figure by name; false when the board did not give it. */
bool board_qemu_figure(const board_qemu_t *b, const char *name, uint32_t *value);
/* Quit qemu ("#q", then a kill if it does not end); its exit status or -1. */
int board_qemu_stop(board_qemu_t *b);
/* The ELF beside the tensile executable: DIR/mcu/tensile-mps2.elf. */
void board_qemu_default_elf(char *out, size_t n);

#endif /* BOARD_QEMU_H */
