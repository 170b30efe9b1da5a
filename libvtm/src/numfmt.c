/*
 * numfmt.c -- printf's "%.*g" for the traces CSV, exactly, at a tenth of the cost.
 *
 * glibc's printf converts a double by exact multi-precision arithmetic (printf_fp): 2600
 * instructions a number, 10 % of a run of the 10-volume ring. Here x = m 2^e (m < 2^53) is
 * rounded to P significant digits with 128-bit integers: q = x / 10^k, k = X - (P - 1)
 * for the decimal exponent X, with the remainder compared against half the divisor (a shift for the
 * common case of a value below 10^(P-1) with a fraction), ties
 * to even (printf's rounding in the default rounding mode). That is exact whenever the
 * numerator and divisor fit in 128 bits, which covers 1e-13 <= |x| < 1e30 or so for
 * P = 10; anything else (zero's sign aside: zero, tiny, huge, inf, nan, other rounding
 * modes) goes to snprintf itself. The layout then follows C11 7.21.6.1 for %g: style e if
 * X < -4 or X >= P, else style f with P - 1 - X decimals, trailing zeros and a bare point
 * removed. tests/test_numfmt.c compares it with snprintf on a million values.
 */
#include <fenv.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "internal.h"

#if defined(__SIZEOF_INT128__)
typedef unsigned __int128 u128;

static const uint64_t p10[20] = {1ull, 10ull, 100ull, 1000ull, 10000ull, 100000ull, 1000000ull,
                                 10000000ull, 100000000ull, 1000000000ull, 10000000000ull,
                                 100000000000ull, 1000000000000ull, 10000000000000ull,
                                 100000000000000ull, 1000000000000000ull,
                                 10000000000000000ull, 100000000000000000ull,
                                 1000000000000000000ull, 10000000000000000000ull};

/* 10^k for 0 <= k <= 38 (10^38 < 2^127). */
static u128 pow10_u128(int k)
{
    return k < 20 ? (u128)p10[k] : (u128)p10[19] * p10[k - 19];
}

/* round(|x| / 10^k) ties to even into *q; 0 when that cannot be done exactly here. */
static int scaled(uint64_t m, int e, int k, uint64_t *q)
{
    u128 num, den, quo, rem;
    if (k >= 0) {
        if (k > 38)
            return 0;
        den = pow10_u128(k);
        if (e >= 0) {
            if (e > 73)
                return 0;
            num = (u128)m << e;
        } else {
            /* den << -e must stay below 2^127: den < 2^(3.33 k + 1) */
            if (-e + (k * 10 + 2) / 3 + 1 > 126)
                return 0;
            num = m;
            den <<= -e;
        }
    } else {
        if (-k > 22) /* m 10^-k < 2^53 10^22 < 2^127 */
            return 0;
        num = (u128)m * pow10_u128(-k);
        if (e >= 0) {
            if (e > 40 || (num >> (127 - e)) != 0)
                return 0;
            num <<= e;
            *q = (uint64_t)num;
            return (num >> 64) == 0;
        }
        if (-e > 126)
            return 0;
        /* a division by 2^-e: a shift, the remainder's top bit the half */
        u128 half = (u128)1 << (-e - 1);
        quo = num >> -e;
        rem = num & ((half << 1) - 1);
        if (quo >> 64)
            return 0;
        uint64_t r = (uint64_t)quo;
        if (rem > half || (rem == half && (r & 1)))
            r++;
        *q = r;
        return 1;
    }
    quo = num / den;
    rem = num - quo * den;
    if (quo >> 64)
        return 0;
    uint64_t r = (uint64_t)quo;
    u128 twice = rem << 1;
    if (twice > den || (twice == den && (r & 1)))
        r++;
    *q = r;
    return 1;
}

static int fast_g(char *buf, double x, int prec, const char *point)
{
    if (x == 0 && prec >= 1) { /* "0" and "-0" */
        char *o = buf;
        if (signbit(x))
            *o++ = '-';
        *o++ = '0';
        *o = 0;
        return (int)(o - buf);
    }
    if (!isfinite(x) || prec < 1 || prec > 17 || fegetround() != FE_TONEAREST)
        return -1;
    uint64_t bits, m;
    memcpy(&bits, &x, sizeof bits);
    int be = (int)(bits >> 52 & 0x7ff), e; /* |x| = m 2^e */
    m = bits & ((1ull << 52) - 1);
    if (be) {
        m |= 1ull << 52;
        e = be - 1075;
    } else {
        e = -1074; /* subnormal */
    }
    int X = (int)floor(log10(fabs(x)));
    uint64_t q = 0;
    for (int tries = 0;; tries++) {
        if (tries > 3 || !scaled(m, e, X - (prec - 1), &q))
            return -1;
        if (q < p10[prec - 1])
            X--;
        else if (q > p10[prec])
            X++;
        else
            break;
    }
    /* 10^(P-1) may be a value just below it rounded up at too high an X: 99.99999999999999
     * at P = 16 reads 1000000000000000 at X = 2 but has 16 digits at X = 1 */
    uint64_t q1;
    if (q == p10[prec - 1]) {
        if (!scaled(m, e, X - 1 - (prec - 1), &q1))
            return -1;
        if (q1 < p10[prec]) {
            q = q1;
            X--;
        }
    }
    if (q == p10[prec]) { /* rounded up to the next power of ten */
        q = p10[prec - 1];
        X++;
    }
    char dig[20];
    for (int i = prec - 1; i >= 0; i--) {
        dig[i] = (char)('0' + q % 10);
        q /= 10;
    }
    char *o = buf;
    if (signbit(x))
        *o++ = '-';
    size_t plen = strlen(point);
    if (X < -4 || X >= prec) {
        int last = prec - 1;
        while (last > 0 && dig[last] == '0')
            last--;
        *o++ = dig[0];
        if (last > 0) {
            memcpy(o, point, plen);
            o += plen;
            memcpy(o, dig + 1, (size_t)last);
            o += last;
        }
        *o++ = 'e';
        *o++ = X < 0 ? '-' : '+';
        int a = X < 0 ? -X : X;
        if (a >= 100)
            *o++ = (char)('0' + a / 100);
        *o++ = (char)('0' + a / 10 % 10);
        *o++ = (char)('0' + a % 10);
    } else if (X >= 0) {
        memcpy(o, dig, (size_t)X + 1);
        o += X + 1;
        int last = prec - 1;
        while (last > X && dig[last] == '0')
            last--;
        if (last > X) {
            memcpy(o, point, plen);
            o += plen;
            memcpy(o, dig + X + 1, (size_t)(last - X));
            o += last - X;
        }
    } else {
        *o++ = '0';
        memcpy(o, point, plen);
        o += plen;
        for (int i = 0; i < -X - 1; i++)
            *o++ = '0';
        int last = prec - 1;
        while (last > 0 && dig[last] == '0')
            last--;
        memcpy(o, dig, (size_t)last + 1);
        o += last + 1;
    }
    *o = 0;
    return (int)(o - buf);
}
#endif

int vtm__format_g(char *buf, size_t size, double x, int prec, const char *point)
{
#if defined(__SIZEOF_INT128__)
    /* the longest fast answer: sign, 17 digits, a point of up to 8 bytes, e-308 */
    if (size >= 40 && point && strlen(point) <= 8) {
        int n = fast_g(buf, x, prec, point);
        if (n >= 0)
            return n;
    }
#else
    (void)point;
#endif
    return snprintf(buf, size, "%.*g", prec, x);
}
