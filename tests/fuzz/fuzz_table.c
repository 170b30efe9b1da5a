/*
 * fuzz_table.c -- tables: inline ones and table files, through a model.
 *
 * Input: MODEL, optionally followed by a line "%%" and the text of a table
 * file: "MODEL\n%%\nCSV". The CSV part (empty when there is none) is written
 * to t.csv in the harness's temporary folder, where the model's relative
 * paths resolve, so `tables: {t: {file: t.csv, ...}}` reads it. The model
 * goes through the whole model stage (model.c read_tables and
 * read_table_file, units of the axes, build.c with the lookups that use the
 * tables); every table of a loaded model is then checked and looked up at
 * and between its grid points and beyond its ends (table.c, fuzz.h).
 */
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char sep[] = "\n%%\n";
    const uint8_t *cut = memmem(data, size, sep, sizeof sep - 1);
    size_t nmodel = cut ? (size_t)(cut - data) : size;
    const uint8_t *csv = cut ? cut + sizeof sep - 1 : data + size;
    fuzz_write_tmp(0, "t.csv", csv, (size_t)(data + size - csv));
    char *text = fuzz_cstring(data, nmodel);
    if (text) {
        fuzz_load_model(text, fuzz_tmpdir());
        free(text);
    }
    return 0;
}
