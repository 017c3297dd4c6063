/* ----------------------------------------------------------------------
   viscocrack - fix kelvin/break/events (see the header)

   fix ID group kelvin/break/events N file [append yes|no]
------------------------------------------------------------------------- */

#include "fix_kelvin_break_events.h"
#include "viscocrack_compat.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "update.h"

#include <algorithm>
#include <cstring>
#include <numeric>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ---------------------------------------------------------------------- */

FixKelvinBreakEvents::FixKelvinBreakEvents(LAMMPS *_lmp, int narg, char **arg) :
    Fix(_lmp, narg, arg), fp(nullptr), nwritten(0)
{
  if (narg < 5)
    error->all(FLERR, "Fix kelvin/break/events needs: fix ID group kelvin/break/events N file "
                      "[append yes|no]");
  nevery = utils::inumeric(FLERR, arg[3], false, lmp);
  if (nevery <= 0)
    error->all(FLERR, "Fix kelvin/break/events: N = {} is out of range; need N >= 1", arg[3]);
  const std::string file = arg[4];

  int append = 0;
  int iarg = 5;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "append") == 0) {
      if (iarg + 1 >= narg) error->all(FLERR, "Fix kelvin/break/events: append needs yes or no");
      append = vccompat::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else {
      error->all(FLERR, "Fix kelvin/break/events: unknown keyword {}; allowed: append", arg[iarg]);
    }
  }

  if (comm->me == 0) {
    fp = fopen(file.c_str(), append ? "a" : "w");
    if (!fp)
      error->one(FLERR, "Fix kelvin/break/events: cannot open file {}: {}", file,
                 utils::getsyserror());
    if (!append || ftell(fp) == 0) {
      fprintf(fp, "# kelvin/break broken-bond events, one row per bond, written by viscocrack\n");
      fprintf(fp, "# step time id1 id2 x y z stretch\n");
      fflush(fp);
    }
  }
}

/* ---------------------------------------------------------------------- */

FixKelvinBreakEvents::~FixKelvinBreakEvents()
{
  if (fp) fclose(fp);
}

/* ---------------------------------------------------------------------- */

int FixKelvinBreakEvents::setmask()
{
  return END_OF_STEP;
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakEvents::init()
{
  if (!force->bond || !utils::strmatch(force->bond_style, "^kelvin/break"))
    error->all(FLERR, "Fix kelvin/break/events requires bond style kelvin/break");
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakEvents::setup(int)
{
  flush();
}

void FixKelvinBreakEvents::end_of_step()
{
  flush();
}

void FixKelvinBreakEvents::post_run()
{
  flush();
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakEvents::bond_broken(const KelvinBreakRecord &b)
{
  if (!b.record) return;
  const tagint id1 = b.lo, id2 = b.hi;
  const double *xmid = b.xmid;
  const double stretch = b.dr;
  const int *mask = atom->mask;
  const int i1 = atom->map(id1), i2 = atom->map(id2);
  if (i1 >= 0 && !(mask[i1] & groupbit)) return;
  if (i2 >= 0 && !(mask[i2] & groupbit)) return;
  // the time of the crossing (bond_style kelvin/break substep yes), else of the step
  const double time =
      update->atime + (update->ntimestep - update->atimestep) * update->dt - b.delay;
  const double row[NFIELDS] = {(double) update->ntimestep,
                               time,
                               (double) id1,
                               (double) id2,
                               xmid[0],
                               xmid[1],
                               xmid[2],
                               stretch};
  buffer.insert(buffer.end(), row, row + NFIELDS);
}

/* ----------------------------------------------------------------------
   gather pending rows on rank 0, sort by (step, id1, id2), write, flush
------------------------------------------------------------------------- */

void FixKelvinBreakEvents::flush()
{
  const int nme = static_cast<int>(buffer.size());
  const int nprocs = comm->nprocs;
  std::vector<int> counts(nprocs), displs(nprocs);
  MPI_Gather(&nme, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, world);

  std::vector<double> all;
  if (comm->me == 0) {
    int total = 0;
    for (int p = 0; p < nprocs; p++) {
      displs[p] = total;
      total += counts[p];
    }
    all.resize(std::max(total, 1));
  }
  MPI_Gatherv(buffer.data(), nme, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE,
              0, world);
  buffer.clear();

  if (comm->me != 0) return;
  const int nrows = (displs.empty() ? 0 : displs[nprocs - 1] + counts[nprocs - 1]) / NFIELDS;
  if (nrows == 0) return;

  std::vector<int> order(nrows);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&all](int a, int b) {
    const double *ra = &all[a * NFIELDS], *rb = &all[b * NFIELDS];
    for (int c : {0, 2, 3})
      if (ra[c] != rb[c]) return ra[c] < rb[c];
    return false;
  });
  for (int r : order) {
    const double *row = &all[r * NFIELDS];
    fprintf(fp, "%lld %.17g %lld %lld %.17g %.17g %.17g %.17g\n", (long long) row[0], row[1],
            (long long) row[2], (long long) row[3], row[4], row[5], row[6], row[7]);
  }
  fflush(fp);
  nwritten += nrows;
}

/* ---------------------------------------------------------------------- */

double FixKelvinBreakEvents::memory_usage()
{
  return (double) buffer.capacity() * sizeof(double);
}
