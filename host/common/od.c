/* od.c - the controller's object dictionary for outside tools (see od.h). */
#include "od.h"
#include <string.h> /* strchr, strlen */

static const char *const stored_unit[PARAM_COUNT] = {
#define PARAM(id, od, key, unit, scale, stored, min, max, def, access, help) [PARAM_##id] = stored,
#include "firmware/params.def"
#undef PARAM
};

const char *od_stored_unit(param_id_t id)
{
    return id < PARAM_COUNT ? stored_unit[id] : "";
}

void od_factor_text(char *buf, size_t n, int32_t scale)
{
    int decimals = 0;
    int32_t s = scale;
    while (s >= 10 && s % 10 == 0) {
        s /= 10;
        decimals++;
    }
    if (s == 1)
        snprintf(buf, n, "%.*f", decimals, 1.0 / scale); /* a power of ten: exact decimal text */
    else
        snprintf(buf, n, "%.17g", 1.0 / scale);
}

/* CiA 306: the file, the device, the comments. */
static const char *const header[] = {
    "[FileInfo]",
    "FileName=tensile.eds",
    "FileVersion=1",
    "FileRevision=0",
    "EDSVersion=4.0",
    "Description=tensile tester controller (node 1): its parameters as a CANopen object dictionary",
    "CreatedBy=tensile eds, from firmware/params.def",
    "",
    "[DeviceInfo]",
    "VendorName=tensile",
    "VendorNumber=0x00000000",
    "ProductName=tensile tester controller",
    "ProductNumber=0x00000000",
    "RevisionNumber=0x00000000",
    "OrderCode=",
    "BaudRate_10=0",
    "BaudRate_20=0",
    "BaudRate_50=0",
    "BaudRate_125=0",
    "BaudRate_250=0",
    "BaudRate_500=0",
    "BaudRate_800=1",
    "BaudRate_1000=1",
    "SimpleBootUpMaster=0",
    "SimpleBootUpSlave=1",
    "Granularity=0",
    "DynamicChannelsSupported=0",
    "GroupMessaging=0",
    "NrOfRXPDO=1",
    "NrOfTXPDO=4",
    "LSS_Supported=0",
    "",
    "[DummyUsage]",
    "Dummy0001=0",
    "Dummy0002=0",
    "Dummy0003=0",
    "Dummy0004=0",
    "Dummy0005=0",
    "Dummy0006=0",
    "Dummy0007=0",
    "",
};

static const char *const comments[] = {
    "The controller (node 1) of the tensile tester: every parameter of firmware/params.def is one object,",
    "an INTEGER32 at subindex 0, read and written by expedited SDO (0x601 -> 0x581; docs/firmware.md).",
    "Written by `tensile eds` from that table; tests/unit/host/common/test_eds.c reads it back.",
    "DefaultValue, LowLimit and HighLimit are the stored integers, in StoredUnit (this file's own key);",
    "the value in Unit is the integer times Factor (Factor, Unit, Description: as python-canopen reads them).",
    "A download outside the limits is aborted (0x06090031/32) and changes nothing. DefaultValue is the",
    "factory default: `tensile firmware` boots with sensor_timeout_ms = 100 (docs/transports.md).",
    "Baud rate: the bus's; below ~640 kbit/s the per-tick frames take half of it (docs/transports.md).",
    "Not in this dictionary: the CiA 301 communication objects (0x1000, 0x1001, 0x1017, 0x1018, PDO",
    "parameters), answered with abort 0x06020000; the PDOs are fixed, as docs/tensile.dbc lays them out.",
};

#define N_(a) (sizeof(a) / sizeof((a)[0]))

static void write_object(FILE *out, param_id_t id)
{
    const param_desc_t *d = &param_table[id];
    char factor[32];
    od_factor_text(factor, sizeof factor, d->scale);
    fprintf(out, "[%04X]\n", (unsigned)d->od_index);
    fprintf(out, "ParameterName=%s\n", d->key);
    fprintf(out, "ObjectType=0x7\n");
    fprintf(out, "DataType=0x0004\n");
    fprintf(out, "AccessType=rw\n");
    fprintf(out, "DefaultValue=%ld\n", (long)d->def);
    fprintf(out, "LowLimit=%ld\n", (long)d->min);
    fprintf(out, "HighLimit=%ld\n", (long)d->max);
    fprintf(out, "PDOMapping=0\n");
    fprintf(out, "Factor=%s\n", factor);
    fprintf(out, "Unit=%s\n", d->unit);
    fprintf(out, "StoredUnit=%s\n", od_stored_unit(id));
    fprintf(out, "Description=%s%s\n", d->help,
            d->access == PARAM_IDLE ? " (written in IDLE only, SDO abort 0x08000022 otherwise)" : "");
    fprintf(out, "\n");
}

int od_write_eds(FILE *out)
{
    for (size_t i = 0; i < N_(header); i++)
        fprintf(out, "%s\n", header[i]);
    fprintf(out, "[Comments]\nLines=%u\n", (unsigned)N_(comments));
    for (size_t i = 0; i < N_(comments); i++)
        fprintf(out, "Line%u=%s\n", (unsigned)(i + 1), comments[i]);
    fprintf(out, "\n[MandatoryObjects]\nSupportedObjects=0\n\n[OptionalObjects]\nSupportedObjects=0\n\n");
    fprintf(out, "[ManufacturerObjects]\nSupportedObjects=%u\n", (unsigned)PARAM_COUNT);
    for (int i = 0; i < PARAM_COUNT; i++)
        fprintf(out, "%d=0x%04X\n", i + 1, (unsigned)param_table[i].od_index);
    fprintf(out, "\n");
    for (int i = 0; i < PARAM_COUNT; i++)
        write_object(out, (param_id_t)i);
    return ferror(out) ? -1 : 0;
}
