/* ----------------------------------------------------------------------
   viscocrack - compute kelvin/break and compute kelvin/break/atom

   compute ID group kelvin/break          global vector of 3 (extensive)
   compute ID group kelvin/break/atom     per-atom array of 6
   compute ID group kelvin/break/stretch  global array, a row per bond type
------------------------------------------------------------------------- */

#include "compute_kelvin_break.h"
#include "viscocrack_compat.h"

#include "bond_kelvin_break.h"
#include "fix_kelvin_break_accounts.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

#include <cstring>

using namespace LAMMPS_NS;

static BondKelvinBreak *find_bond(LAMMPS *lmp, Error *error, const char *style)
{
  auto bond = dynamic_cast<BondKelvinBreak *>(lmp->force->bond);
  if (!bond) error->all(FLERR, "Compute {} requires bond style kelvin/break", style);
  return bond;
}

static FixKelvinBreakAccounts *find_accounts(Modify *modify, Error *error, const char *style)
{
  auto fix = dynamic_cast<FixKelvinBreakAccounts *>(
      vccompat::get_fix_by_id(modify, BondKelvinBreak::accounts_id));
  if (!fix)
    error->all(FLERR, "Compute {}: the energy books of bond style kelvin/break do not exist yet", style);
  return fix;
}

/* ---------------------------------------------------------------------- */

ComputeKelvinBreak::ComputeKelvinBreak(LAMMPS *_lmp, int narg, char **arg) :
    Compute(_lmp, narg, arg), bond(nullptr)
{
  if (narg != 3) error->all(FLERR, "Compute kelvin/break takes no arguments after the group");
  if (igroup != 0) error->all(FLERR, "Compute kelvin/break: group must be all");
  vector_flag = 1;
  size_vector = FixKelvinBreakAccounts::NPUBLIC;
  extvector = 1;
  vector = new double[size_vector];
}

ComputeKelvinBreak::~ComputeKelvinBreak()
{
  delete[] vector;
}

void ComputeKelvinBreak::init()
{
  bond = find_bond(lmp, error, "kelvin/break");
}

void ComputeKelvinBreak::compute_vector()
{
  invoked_vector = update->ntimestep;
  // the books are created by the bond style's init, which runs before computes are used
  find_accounts(modify, error, "kelvin/break")->totals(vector);
}

/* ---------------------------------------------------------------------- */

ComputeKelvinBreakAtom::ComputeKelvinBreakAtom(LAMMPS *_lmp, int narg, char **arg) :
    Compute(_lmp, narg, arg), bond(nullptr), nmax(0), out(nullptr)
{
  if (narg != 3) error->all(FLERR, "Compute kelvin/break/atom takes no arguments after the group");
  peratom_flag = 1;
  size_peratom_cols = NCOLS;
  pressatomflag = 1;    // ask the integrator for per-atom virials on the steps we are used
  timeflag = 1;
  comm_reverse = 3;
}

ComputeKelvinBreakAtom::~ComputeKelvinBreakAtom()
{
  memory->destroy(out);
}

void ComputeKelvinBreakAtom::init()
{
  bond = find_bond(lmp, error, "kelvin/break/atom");
  bond->request_dashpot_virial();
}

void ComputeKelvinBreakAtom::compute_peratom()
{
  invoked_peratom = update->ntimestep;
  if (atom->nmax > nmax) {
    memory->destroy(out);
    nmax = atom->nmax;
    memory->create(out, nmax, NCOLS, "kelvin/break/atom:out");
    array_atom = out;
  }
  double *const *w = bond->dashpot_virial();
  if (!w)
    error->all(FLERR,
               "Compute kelvin/break/atom: the dashpot virial was not computed on step {}; "
               "use this compute only in dumps, thermo or fixes that request it on that step",
               update->ntimestep);

  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int ncomm = force->newton_bond ? nall : nlocal;
  // stress*volume with the sign of compute stress/atom (tension positive)
  const double s = -force->nktv2p;
  for (int i = 0; i < ncomm; i++) {
    out[i][3] = s * w[i][0];
    out[i][4] = s * w[i][1];
    out[i][5] = s * w[i][3];
  }
  if (force->newton_bond) vccompat::reverse_comm(comm, this);

  auto books = find_accounts(modify, error, "kelvin/break/atom");
  books->collect_ghosts();
  const int *mask = atom->mask;
  for (int i = 0; i < nlocal; i++) {
    if (mask[i] & groupbit) {
      for (int c = 0; c < FixKelvinBreakAccounts::NPUBLIC; c++) out[i][c] = books->value(i, c);
    } else {
      for (int c = 0; c < NCOLS; c++) out[i][c] = 0.0;
    }
  }
}

int ComputeKelvinBreakAtom::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    buf[m++] = out[i][3];
    buf[m++] = out[i][4];
    buf[m++] = out[i][5];
  }
  return m;
}

void ComputeKelvinBreakAtom::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int i = 0; i < n; i++) {
    const int j = list[i];
    out[j][3] += buf[m++];
    out[j][4] += buf[m++];
    out[j][5] += buf[m++];
  }
}

double ComputeKelvinBreakAtom::memory_usage()
{
  return (double) nmax * NCOLS * sizeof(double);
}

/* ---------------------------------------------------------------------- */

ComputeKelvinBreakStretch::ComputeKelvinBreakStretch(LAMMPS *_lmp, int narg, char **arg) :
    Compute(_lmp, narg, arg), bond(nullptr), nrows(0), out(nullptr)
{
  if (narg != 3)
    error->all(FLERR, "Compute kelvin/break/stretch takes no arguments after the group");
  if (igroup != 0) error->all(FLERR, "Compute kelvin/break/stretch: group must be all");
  array_flag = 1;
  nrows = atom->nbondtypes;
  if (nrows < 1) error->all(FLERR, "Compute kelvin/break/stretch needs bond types");
  size_array_rows = nrows;
  size_array_cols = NCOLS;
  extarray = 0;
  memory->create(out, nrows, NCOLS, "kelvin/break/stretch:out");
  array = out;
}

ComputeKelvinBreakStretch::~ComputeKelvinBreakStretch()
{
  memory->destroy(out);
}

void ComputeKelvinBreakStretch::init()
{
  bond = find_bond(lmp, error, "kelvin/break/stretch");
  bond->request_stretch_watch();
}

void ComputeKelvinBreakStretch::compute_array()
{
  invoked_array = update->ntimestep;
  std::vector<BondKelvinBreak::StretchMax> mine;
  bond->take_stretch(mine);
  struct { double v; int rank; } in[2], res[2];
  for (int t = 1; t <= nrows; t++) {
    const auto &m = mine[t];
    in[0] = {m.absval, comm->me};
    in[1] = {m.ten, comm->me};
    MPI_Allreduce(in, res, 2, MPI_DOUBLE_INT, MPI_MAXLOC, world);
    double where[6] = {m.absx, m.absy, (double) m.abs_step, m.tenx, m.teny, (double) m.ten_step};
    MPI_Bcast(where, 3, MPI_DOUBLE, res[0].rank, world);
    MPI_Bcast(where + 3, 3, MPI_DOUBLE, res[1].rank, world);
    double *row = out[t - 1];
    row[0] = res[0].v;
    row[1] = where[0];
    row[2] = where[1];
    row[3] = where[2];
    row[4] = res[1].v;
    row[5] = where[3];
    row[6] = where[4];
    row[7] = where[5];
  }
}
