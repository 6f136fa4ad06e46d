/* screen.h - the interactive console's terminal: the picture of a session, and its keys.
 *
 * A plain refreshing screen with ANSI (VT100) escapes, no curses library
 * (docs/console.md says why): screen_render() writes the whole picture as
 * plain text lines (a test reads them as they are), screen_draw() puts them
 * on the terminal over the last ones, and screen_input_byte() turns the
 * bytes of the keyboard into typed lines and the few keys that act at once.
 * The session itself is operator.h's; nothing here sends a frame. */
#ifndef SCREEN_H
#define SCREEN_H

#include <stdbool.h>  /* bool */
#include <stddef.h>   /* size_t */
#include <stdio.h>    /* FILE */
#include "operator.h" /* op_t */

/* The chart's plot area, in characters. */
#define SCREEN_CHART_COLS 60
#define SCREEN_CHART_ROWS 10
#define SCREEN_INPUT_MAX 160

/* What the screen shows besides the session. */
typedef struct {
    const char *bus;      /* --bus */
    const char *out_dir;  /* where the next test goes */
    const char *input;    /* the line being typed */
    int cols;             /* the terminal's width: log lines are cut to it (0: 80) */
} screen_view_t;

/* The picture, lines ending in '\n', into out (n bytes; cut short if
 * smaller). Returns the line of the prompt (0-based), where the cursor goes. */
int screen_render(const op_t *op, const screen_view_t *view, char *out, size_t n);
/* text over the previous picture: home, each line cleared to its end, the
 * rest of the screen cleared, the cursor after the typed text on prompt_line. */
void screen_draw(FILE *tty, const char *text, int prompt_line, size_t input_len);

/* The terminal in a mode for keys (no echo, no line editing, signals kept:
 * Ctrl-C is a stop), on the alternate screen; false with errno where stdin
 * is no terminal. screen_leave() puts it back as it was. */
bool screen_enter(int fd, FILE *tty);
void screen_leave(int fd, FILE *tty);

/* The keyboard: a line being typed, and the state of an escape sequence. */
typedef struct {
    char line[SCREEN_INPUT_MAX + 1];
    size_t len;
    int esc; /* 0, 1 after ESC, 2 after ESC [ or ESC O */
} screen_input_t;

/* One byte from the keyboard. true when it completes a command, written
 * into cmd: a typed line at Enter, or what a key does at once on an empty
 * line: Up "jog up", Down "jog down", Space "stop". Backspace edits, Ctrl-U
 * clears the line; other control bytes and unknown sequences are ignored. */
bool screen_input_byte(screen_input_t *in, unsigned char byte, char *cmd, size_t n);

#endif /* SCREEN_H */
