/* ----------------------------------------------------------------------
   viscocrack - the numbers of a LAMMPS text dump frame, parsed in C++

   numpy's loadtxt takes about 0.3 us per number (4 us per atom of a crack
   dump frame, the largest part of `viscocrack analyze`); std::from_chars
   gives the same correctly rounded doubles about 6 times faster.  Loaded
   with ctypes by viscocrack/analysis/dump2d.py, which falls back to
   loadtxt when this library is absent.
------------------------------------------------------------------------- */

#include <charconv>
#include <system_error>

static inline bool blank(char c) { return c == ' ' || c == '\n' || c == '\t' || c == '\r'; }

/* whitespace-separated numbers of buf[0, len) into out[0, maxn).  Returns how many, or
   -1 when a token is not a number (stop: its offset), -2 when there are more than maxn
   (stop: the offset of the first one too many). */
extern "C" long vc_parse_doubles(const char *buf, long len, double *out, long maxn,
                                 long *stop)
{
  const char *p = buf;
  const char *const end = buf + len;
  long n = 0;
  while (true) {
    while (p < end && blank(*p)) p++;
    if (p >= end) break;
    if (n >= maxn) {
      *stop = p - buf;
      return -2;
    }
    // from_chars takes no leading '+' (strtod and loadtxt do)
    const char *q = (*p == '+' && p + 1 < end && p[1] != '-' && p[1] != '+') ? p + 1 : p;
    double v;
    const auto r = std::from_chars(q, end, v);
    if (r.ec != std::errc() || (r.ptr < end && !blank(*r.ptr))) {
      *stop = p - buf;
      return -1;
    }
    out[n++] = v;
    p = r.ptr;
  }
  *stop = p - buf;
  return n;
}
