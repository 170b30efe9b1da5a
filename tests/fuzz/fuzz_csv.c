/*
 * fuzz_csv.c -- the CSV reader (input.c) and time-series inputs read from it.
 *
 * Input: the bytes of a CSV file, written to a temporary file (the reader
 * takes a path). vtm__csv_read must return rows whose shape is consistent
 * (nrows, nfields, cells, lines increasing). Then the same file is the
 * `drive` input of a small model (columns time, a in degC, b in W; linear
 * interpolation for an even size, previous for an odd one), loaded through
 * model.c and build.c, and the input is probed (fuzz.h).
 */
#include "fuzz.h"

static const char model_fmt[] =
    "vtm: 1\n"
    "name: fuzz_csv\n"
    "inputs:\n"
    "  drive:\n"
    "    file: in.csv\n"
    "    interpolation: %s\n"
    "    time: {column: time, unit: %s}\n"
    "    columns: {a: {column: a, unit: degC}, b: {column: b, unit: W}}\n"
    "components:\n"
    "  block:  {type: thermal_mass, C: \"1 kJ/K\", T0: \"20 degC\"}\n"
    "  heater: {type: heat_source, node: block, Q: drive.b}\n";

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char msg[1024] = "", model[1024];
    vtm__csv csv;
    const char *path = fuzz_write_tmp(0, "in.csv", data, size);
    if (vtm__csv_read(path, &csv, msg, sizeof msg) == 0) {
        FUZZ_CHECK(csv.nrows >= 0, "%d rows", csv.nrows);
        FUZZ_CHECK(csv.ncols == (csv.nrows ? csv.nfields[0] : 0), "ncols %d", csv.ncols);
        for (int r = 0; r < csv.nrows; r++) {
            FUZZ_CHECK(csv.nfields[r] >= 1, "row %d has %d fields", r, csv.nfields[r]);
            FUZZ_CHECK(csv.line[r] >= 1 && (r == 0 || csv.line[r] > csv.line[r - 1]),
                       "row %d on line %d", r, csv.line[r]);
            for (int c = 0; c < csv.nfields[r]; c++) {
                FUZZ_CHECK(csv.cell[r][c] != NULL, "cell %d,%d", r, c);
                (void)strlen(csv.cell[r][c]); /* NUL-terminated inside its block (ASan) */
            }
        }
        vtm__csv_free(&csv);
    } else {
        FUZZ_CHECK(msg[0] != 0, "failed read without a message");
        FUZZ_CHECK(csv.nrows == 0 && !csv.cell, "failed read kept rows");
    }

    snprintf(model, sizeof model, model_fmt, size % 2 ? "previous" : "linear",
             size % 4 < 2 ? "s" : "min");
    fuzz_load_model(model, fuzz_tmpdir());
    return 0;
}
