/* ----------------------------------------------------------------------
   viscocrack - fix kelvin/break/seed (see the header)

   fix ID group kelvin/break/seed axis line start speed [release D] [length L] [band B]
                                  [substep yes|no]

   axis   = y or x: the direction the seed (and the crack) grows
   line   = coordinate of the cut line across which bonds are cut (x = line
            for axis y)
   start  = coordinate along axis where the cut begins (the lower edge)
   speed  = speed of the cut front along axis (distance/time)
   release D = stop cutting once the crack tip runs D ahead of the front
               (default 3.0; 0 disables)
   length L  = stop cutting once the front reaches start + L (default: no limit)
   band B    = only breaks within B of the line move the crack tip (default: all)
   substep   = yes: cut each bond at the time the front passes it (bond style substep)

   Global vector: 1 front position, 2 state (0 cutting, 1 released by the
   crack, 2 stopped at its length), 3 crack tip (largest midpoint coordinate
   along axis of any broken kelvin/break bond), 4 time of release (-1 before),
   5 bonds cut by this fix.
------------------------------------------------------------------------- */

#include "fix_kelvin_break_seed.h"

#include "bond_kelvin_break.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "neighbor.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ---------------------------------------------------------------------- */

FixKelvinBreakSeed::FixKelvinBreakSeed(LAMMPS *_lmp, int narg, char **arg) :
    Fix(_lmp, narg, arg), axis(1), perp(0), line(0.0), start(0.0), speed(0.0), margin(3.0),
    length(std::numeric_limits<double>::infinity()), elapsed(0.0), released(0), t_release(-1.0),
    front(0.0), tip_known(-1.0e300), tip_local(-1.0e300),
    band(std::numeric_limits<double>::infinity()), ncut(0), substep(0), bond(nullptr)
{
  if (narg < 7)
    error->all(FLERR, "Fix kelvin/break/seed needs: fix ID group kelvin/break/seed axis line "
                      "start speed [release D] [length L] [band B] [substep yes|no]");
  if (strcmp(arg[3], "y") == 0) {
    axis = 1;
    perp = 0;
  } else if (strcmp(arg[3], "x") == 0) {
    axis = 0;
    perp = 1;
  } else {
    error->all(FLERR, "Fix kelvin/break/seed: axis = {} is not allowed; use x or y", arg[3]);
  }
  line = utils::numeric(FLERR, arg[4], false, lmp);
  start = utils::numeric(FLERR, arg[5], false, lmp);
  speed = utils::numeric(FLERR, arg[6], false, lmp);
  if (!(speed > 0.0))
    error->all(FLERR, "Fix kelvin/break/seed: speed = {} is out of range; need speed > 0", arg[6]);

  int iarg = 7;
  while (iarg < narg) {
    if (iarg + 1 >= narg) error->all(FLERR, "Fix kelvin/break/seed: keyword {} needs a value", arg[iarg]);
    if (strcmp(arg[iarg], "release") == 0) {
      margin = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(margin >= 0.0))
        error->all(FLERR, "Fix kelvin/break/seed: release = {} is out of range; need D >= 0 (0: never)",
                   arg[iarg + 1]);
    } else if (strcmp(arg[iarg], "band") == 0) {
      band = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(band > 0.0))
        error->all(FLERR, "Fix kelvin/break/seed: band = {} is out of range; need B > 0",
                   arg[iarg + 1]);
    } else if (strcmp(arg[iarg], "length") == 0) {
      length = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(length > 0.0))
        error->all(FLERR, "Fix kelvin/break/seed: length = {} is out of range; need L > 0",
                   arg[iarg + 1]);
    } else if (strcmp(arg[iarg], "substep") == 0) {
      // (utils::logical is not in every LAMMPS the plugin builds against)
      if (strcmp(arg[iarg + 1], "yes") == 0)
        substep = 1;
      else if (strcmp(arg[iarg + 1], "no") == 0)
        substep = 0;
      else
        error->all(FLERR, "Fix kelvin/break/seed: substep = {} is not allowed; use yes or no",
                   arg[iarg + 1]);
    } else {
      error->all(FLERR, "Fix kelvin/break/seed: unknown keyword {}; allowed: release, length, band, substep", arg[iarg]);
    }
    iarg += 2;
  }

  vector_flag = 1;
  size_vector = 5;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
  front = start;
}

/* ---------------------------------------------------------------------- */

int FixKelvinBreakSeed::setmask()
{
  return PRE_FORCE;
}

void FixKelvinBreakSeed::init()
{
  bond = dynamic_cast<BondKelvinBreak *>(force->bond);
  if (!bond) error->all(FLERR, "Fix kelvin/break/seed requires bond style kelvin/break");
  if (substep && !bond->substep_on() && comm->me == 0)
    error->warning(FLERR, "Fix kelvin/break/seed: substep yes cuts at the step, as substep no "
                          "does, while bond style kelvin/break has substep no");

  // a cut line outside the group's atoms crosses no bond: say so once, it is a typo
  double lo_me = 1e300, hi_me = -1e300, lo, hi;
  double **x = atom->x;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit) {
      lo_me = std::min(lo_me, x[i][perp]);
      hi_me = std::max(hi_me, x[i][perp]);
    }
  MPI_Allreduce(&lo_me, &lo, 1, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(&hi_me, &hi, 1, MPI_DOUBLE, MPI_MAX, world);
  if (comm->me == 0 && !released && (line <= lo || line >= hi))
    error->warning(FLERR, "Fix kelvin/break/seed: the cut line {} = {} lies outside the atoms "
                          "of group {} ({} to {}): it crosses no bond and cuts nothing",
                   perp ? "y" : "x", line, group->names[igroup], lo, hi);
}

double FixKelvinBreakSeed::now() const
{
  return update->atime + (update->ntimestep - update->atimestep) * update->dt;
}

/* ---------------------------------------------------------------------- */

double FixKelvinBreakSeed::tip()
{
  double mine = tip_local, all;
  MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, MPI_MAX, world);
  tip_known = std::max(tip_known, all);
  return tip_known;
}

/* ----------------------------------------------------------------------
   the tip: only breaks within band of the line count (breaks at the grips,
   for instance, do not make a crack tip)
------------------------------------------------------------------------- */

void FixKelvinBreakSeed::bond_broken(const KelvinBreakRecord &b)
{
  if (fabs(b.xmid[perp] - line) <= band) tip_local = std::max(tip_local, b.xmid[axis]);
}

/* ----------------------------------------------------------------------
   cut every intact bond that crosses the line behind the front; both ranks
   holding a bond (newton_bond off) see the same coordinates and cut it alike
------------------------------------------------------------------------- */

void FixKelvinBreakSeed::cut()
{
  double **x = atom->x;
  int **bondlist = neighbor->bondlist;
  const int nbondlist = neighbor->nbondlist;
  const int *mask = atom->mask;
  bigint mine = 0;
  // only periodic directions can put two copies of a midpoint at different places
  const int wrap = domain->periodicity[axis] || domain->periodicity[perp];
  // substep yes: each cut at the time the front passed the bond (the front of the clock,
  // also past a length stop); the bond style cuts at the step where it cannot do that
  const double front_now = start + speed * elapsed;
  for (int n = 0; n < nbondlist; n++) {
    if (bondlist[n][2] <= 0) continue;
    const int i1 = bondlist[n][0], i2 = bondlist[n][1];
    if (!(mask[i1] & groupbit) || !(mask[i2] & groupbit)) continue;
    // decide on the midpoint mapped into the box, so that every copy of a bond across
    // a periodic boundary (newton_bond off: one per rank) decides alike
    double dx[3], xm[3];
    for (int c = 0; c < 3; c++) {
      dx[c] = x[i1][c] - x[i2][c];
      xm[c] = x[i1][c] - 0.5 * dx[c];
    }
    if (wrap) domain->remap(xm);
    if (fabs(xm[perp] - line) >= 0.5 * fabs(dx[perp])) continue;
    if (xm[axis] >= front) continue;
    // count once: where the lower-ID atom is owned (the event file's rule)
    const int lo = (atom->tag[i1] < atom->tag[i2]) ? i1 : i2;
    if (force->newton_bond || lo < atom->nlocal) mine++;
    if (substep)
      // the front passed the midpoint (front_now - xm) / speed before now
      bond->cut_bond_at(n, (front_now - xm[axis]) / speed);
    else
      bond->cut_bond(n);
  }
  bigint all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  ncut += all;
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakSeed::setup_pre_force(int)
{
  if (released) return;
  front = start + speed * elapsed;
  cut();
}

void FixKelvinBreakSeed::pre_force(int)
{
  if (released) return;
  // the cut's own clock: restarts do not always restore the simulation time
  elapsed += update->dt;
  front = start + speed * elapsed;
  if (front >= start + length) {
    front = start + length;
    cut();
    released = 2;
    t_release = now();
    return;
  }
  cut();
  if (margin > 0.0 && tip() > front + margin) {
    released = 1;
    t_release = now();
  }
}

/* ---------------------------------------------------------------------- */

double FixKelvinBreakSeed::compute_vector(int i)
{
  switch (i) {
    case 0:
      return front;
    case 1:
      return released;
    case 2:
      return tip();
    case 3:
      return t_release;
    case 4:
      return (double) ncut;
    default:
      return 0.0;
  }
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakSeed::write_restart(FILE *fp)
{
  // called on every rank: reduce the tip now, then proc 0 writes
  tip();
  if (comm->me != 0) return;
  double list[6] = {elapsed, (double) released, t_release, front, (double) ncut, tip_known};
  int size = sizeof(list);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 6, fp);
}

void FixKelvinBreakSeed::restart(char *buf)
{
  auto list = (double *) buf;
  elapsed = list[0];
  released = (int) list[1];
  t_release = list[2];
  front = list[3];
  ncut = (bigint) list[4];
  tip_known = list[5];
  tip_local = std::max(tip_local, tip_known);
}
