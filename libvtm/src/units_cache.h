/*
 * units_cache.h -- UDUNITS-2's answers for the unit strings of the built-in types and of
 * common model files, computed at build time (libvtm/gen/units_cache_gen.c over
 * libvtm/src/units_cache.txt, into build/generated/units_cache.c).
 *
 * Reading the unit database (ut_read_xml) costs more than solving a small model (25 M
 * instructions against 7 M for the 10-volume ring), so units.c answers a unit it finds
 * here without loading udunits at all, and loads the database on the first unit it does
 * not find (a typo, a unit no list names): udunits stays the authority, the cache only
 * remembers what it said. The cache is used only while the database udunits would read is
 * the one it was made from: the same path (ut_get_path_xml) and every udunits2*.xml file
 * there of the same size and modification time. tests/test_units.c checks every entry
 * against udunits at run time.
 */
#ifndef VTM_UNITS_CACHE_H
#define VTM_UNITS_CACHE_H

/* What units.c keeps of a parsed unit (its unit_dims), for one unit text. */
typedef struct vtm__cached_unit {
    const char *text;     /* the unit as units.c passes it to ut_parse (trimmed) */
    signed char e[8];     /* powers of kg m s A K mol cd rad */
    unsigned char other;  /* a basic unit outside those */
    unsigned char galilean; /* udunits made a Galilean unit (scale, offset) of a product */
    double a, b;          /* v_base = v*a + b */
    double scale, offset; /* the Galilean unit's, or 1 and 0 */
} vtm__cached_unit;

typedef struct vtm__cached_file {
    const char *name; /* file name in the database's directory */
    long long size, mtime_sec, mtime_nsec;
} vtm__cached_file;

extern const vtm__cached_unit vtm__units_cache[]; /* sorted by strcmp of text */
extern const int vtm__units_cache_count;
extern const char vtm__units_cache_db[];          /* ut_get_path_xml's answer; "" none */
extern const vtm__cached_file vtm__units_cache_files[];
extern const int vtm__units_cache_nfiles;

#endif /* VTM_UNITS_CACHE_H */
