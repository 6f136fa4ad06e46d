/* canlog.c - candump -l format writer (see canlog.h). */
#include "canlog.h"

void canlog_write(FILE *fp, uint64_t time_us, const char *iface, const struct can_frame *f)
{
    char line[96];
    int n = snprintf(line, sizeof line, "(%010llu.%06llu) %s ", (unsigned long long)(time_us / 1000000U),
                     (unsigned long long)(time_us % 1000000U), iface);
    /* candump: 3 hex digits for a standard id, 8 for extended or error frames */
    if (f->can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG))
        n += snprintf(line + n, sizeof line - (size_t)n, "%08X#",
                      (unsigned)(f->can_id & (CAN_EFF_MASK | CAN_ERR_FLAG)));
    else
        n += snprintf(line + n, sizeof line - (size_t)n, "%03X#", (unsigned)(f->can_id & CAN_SFF_MASK));
    if (f->can_id & CAN_RTR_FLAG) {
        line[n++] = 'R';
    } else {
        static const char hex[] = "0123456789ABCDEF";
        for (int i = 0; i < f->can_dlc && i < 8; i++) {
            line[n++] = hex[f->data[i] >> 4];
            line[n++] = hex[f->data[i] & 15];
        }
    }
    line[n++] = '\n';
    fwrite(line, 1, (size_t)n, fp);
}
