/* ----------------------------------------------------------------------
   viscocrack - internal fix KELVIN/BREAK/ACCOUNTS (see the header)
------------------------------------------------------------------------- */

#include "fix_kelvin_break_accounts.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "output.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

/* ---------------------------------------------------------------------- */

FixKelvinBreakAccounts::FixKelvinBreakAccounts(LAMMPS *_lmp, int narg, char **arg) :
    Fix(_lmp, narg, arg), acc(nullptr), heun_mode(0), dvkick(nullptr), vtmp(nullptr),
    vsave(nullptr), nmax_tmp(0), kick_step(-1), swapped(0), capture(0)
{
  if (narg != 3) error->all(FLERR, "Fix KELVIN/BREAK/ACCOUNTS takes no arguments");
  restart_global = 1;
  restart_peratom = 1;
  peratom_flag = 1;
  size_peratom_cols = NPUBLIC;
  peratom_freq = 1;
  maxexchange = NCOLS + 3;
  comm_reverse = NCOLS;
  comm_forward = 3;
  create_attribute = 1;    // atoms created mid-run start with empty books
  nevery = 1;

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nmax; i++) set_arrays(i);
}

FixKelvinBreakAccounts::~FixKelvinBreakAccounts()
{
  if (copymode) return;
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(acc);
  memory->destroy(dvkick);
  memory->destroy(vtmp);
  memory->destroy(vsave);
}

int FixKelvinBreakAccounts::setmask()
{
  // PRE_FORCE only so that LAMMPS calls setup_pre_force (pre_force itself is empty)
  return POST_NEIGHBOR | PRE_FORCE | POST_FORCE | END_OF_STEP | MIN_POST_FORCE;
}

void FixKelvinBreakAccounts::init()
{
  array_atom = acc;
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Bond style kelvin/break does not support run_style respa");
}

/* ----------------------------------------------------------------------
   ghost rows collect newton_bond contributions (bond loop, seed cuts); they
   are zero from each neighbor build (new ghosts) and after every collection
------------------------------------------------------------------------- */

void FixKelvinBreakAccounts::clear_ghosts()
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  for (int i = nlocal; i < nall; i++)
    for (int j = 0; j < NCOLS; j++) acc[i][j] = 0.0;
}

void FixKelvinBreakAccounts::collect_ghosts()
{
  if (force->newton_bond) comm->reverse_comm(this);
  clear_ghosts();
}

void FixKelvinBreakAccounts::setup_post_neighbor() { clear_ghosts(); }
void FixKelvinBreakAccounts::post_neighbor() { clear_ghosts(); }

/* ---------------------------------------------------------------------- */

void FixKelvinBreakAccounts::grow_tmp()
{
  if (atom->nmax > nmax_tmp) {
    memory->destroy(vtmp);
    memory->destroy(vsave);
    nmax_tmp = atom->nmax;
    memory->create(vtmp, nmax_tmp, 3, "kelvin/break/accounts:vtmp");
    memory->create(vsave, nmax_tmp, 3, "kelvin/break/accounts:vsave");
  }
}

void FixKelvinBreakAccounts::setup_pre_force(int)
{
  swapped = 0;
  const int nlocal = atom->nlocal;
  if (heun_mode) {
    // Heun: the setup evaluation is the first evaluation of the next step
    for (int i = 0; i < nlocal; i++) acc[i][HEAT_NEW] = 0.0;
    return;
  }
  if (kick_step != update->ntimestep) return;

  // dashpots of the setup evaluation see v(n) - dv = v(n-1/2), as in the step that made f(n)
  grow_tmp();
  double **v = atom->v;
  const int nall = nlocal + atom->nghost;
  for (int i = 0; i < nall; i++)
    for (int c = 0; c < 3; c++) vsave[i][c] = v[i][c];
  for (int i = 0; i < nlocal; i++)
    for (int c = 0; c < 3; c++) v[i][c] -= dvkick[i][c];
  comm->forward_comm(this);
  swapped = 1;
}

void FixKelvinBreakAccounts::setup(int)
{
  if (swapped) {
    double **v = atom->v;
    const int nall = atom->nlocal + atom->nghost;
    for (int i = 0; i < nall; i++)
      for (int c = 0; c < 3; c++) v[i][c] = vsave[i][c];
    swapped = 0;
  }
  collect_ghosts();
  if (!heun_mode) book(kick_step == update->ntimestep);
}

/* ----------------------------------------------------------------------
   Velocity Verlet with dashpots evaluated at u_k = v(k-1/2) changes the kinetic
   energy by exactly -dt/4 sum_k u_k.C.(v(k-1/2) + 2 v(k) + v(k+1/2)).  To second
   order in dt this is  dt/4 P_0 + dt sum_{0<k<n} P_k + 3 dt/4 P_n  at step n, with
   P_k = u_k.C.u_k the power of evaluation k: 3/4 of each evaluation is booked at
   once and 1/4 at the next one; the setup evaluation of a fresh run books 1/4.
   (Booking P_k dt at once leaves an O(dt) error (P_0 - P_n) dt/4 in the balance.)
   Heun: each of the two evaluations of a step has weight dt/2 (set by fix heun
   through the bond's dissipation_weight) and is booked whole.
------------------------------------------------------------------------- */

void FixKelvinBreakAccounts::book(int continuation)
{
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    double *a = acc[i];
    if (heun_mode) {
      a[HEAT] += a[HEAT_NEW];
    } else if (!update->setupflag) {
      a[HEAT] += a[HEAT_PENDING] + 0.75 * a[HEAT_NEW];
      a[HEAT_PENDING] = 0.25 * a[HEAT_NEW];
    } else if (!continuation) {
      a[HEAT_PENDING] = 0.25 * a[HEAT_NEW];
    }
    a[HEAT_NEW] = 0.0;
  }
}

void FixKelvinBreakAccounts::post_force(int)
{
  collect_ghosts();
  book(0);
  // last step of the run, or a restart will be written: record the half kick
  const bigint step = update->ntimestep;
  capture = !heun_mode && (step == update->laststep ||
                           (output->restart_flag && step == output->next_restart));
  if (capture) {
    grow_tmp();
    double **v = atom->v;
    for (int i = 0; i < atom->nlocal; i++)
      for (int c = 0; c < 3; c++) vtmp[i][c] = v[i][c];
  }
}

void FixKelvinBreakAccounts::end_of_step()
{
  if (!capture) return;
  double **v = atom->v;
  for (int i = 0; i < atom->nlocal; i++)
    for (int c = 0; c < 3; c++) dvkick[i][c] = v[i][c] - vtmp[i][c];
  kick_step = update->ntimestep;
  capture = 0;
}

void FixKelvinBreakAccounts::min_setup(int) { min_post_force(0); }

void FixKelvinBreakAccounts::min_post_force(int)
{
  // no dynamics: dashpot power of minimizer iterations is not energy dissipated
  collect_ghosts();
  for (int i = 0; i < atom->nlocal; i++) acc[i][HEAT_NEW] = 0.0;
  kick_step = -1;
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakAccounts::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  double list[1] = {(double) kick_step};
  int size = sizeof(list);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 1, fp);
}

void FixKelvinBreakAccounts::restart(char *buf)
{
  auto list = (double *) buf;
  kick_step = (bigint) list[0];
}

/* ---------------------------------------------------------------------- */

int FixKelvinBreakAccounts::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  double **v = atom->v;
  int m = 0;
  for (int i = 0; i < n; i++) {
    const int j = list[i];
    buf[m++] = v[j][0];
    buf[m++] = v[j][1];
    buf[m++] = v[j][2];
  }
  return m;
}

void FixKelvinBreakAccounts::unpack_forward_comm(int n, int first, double *buf)
{
  double **v = atom->v;
  int m = 0;
  for (int i = first; i < first + n; i++) {
    v[i][0] = buf[m++];
    v[i][1] = buf[m++];
    v[i][2] = buf[m++];
  }
}

int FixKelvinBreakAccounts::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int j = 0; j < NCOLS; j++) buf[m++] = acc[i][j];
  return m;
}

void FixKelvinBreakAccounts::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int i = 0; i < n; i++) {
    const int j = list[i];
    for (int c = 0; c < NCOLS; c++) acc[j][c] += buf[m++];
  }
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakAccounts::totals(double *out)
{
  double local[NPUBLIC] = {0.0, 0.0, 0.0};
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++)
    for (int j = 0; j < NPUBLIC; j++) local[j] += acc[i][j];
  MPI_Allreduce(local, out, NPUBLIC, MPI_DOUBLE, MPI_SUM, world);
  out[BROKEN_COUNT] *= 0.5;    // each broken bond was counted at both atoms
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakAccounts::grow_arrays(int nmax)
{
  memory->grow(acc, nmax, NCOLS, "kelvin/break/accounts:acc");
  memory->grow(dvkick, nmax, 3, "kelvin/break/accounts:dvkick");
  array_atom = acc;
}

void FixKelvinBreakAccounts::copy_arrays(int i, int j, int)
{
  for (int c = 0; c < NCOLS; c++) acc[j][c] = acc[i][c];
  for (int c = 0; c < 3; c++) dvkick[j][c] = dvkick[i][c];
}

void FixKelvinBreakAccounts::set_arrays(int i)
{
  for (int c = 0; c < NCOLS; c++) acc[i][c] = 0.0;
  for (int c = 0; c < 3; c++) dvkick[i][c] = 0.0;
}

int FixKelvinBreakAccounts::pack_exchange(int i, double *buf)
{
  for (int c = 0; c < NCOLS; c++) buf[c] = acc[i][c];
  for (int c = 0; c < 3; c++) buf[NCOLS + c] = dvkick[i][c];
  return NCOLS + 3;
}

int FixKelvinBreakAccounts::unpack_exchange(int nlocal, double *buf)
{
  for (int c = 0; c < NCOLS; c++) acc[nlocal][c] = buf[c];
  for (int c = 0; c < 3; c++) dvkick[nlocal][c] = buf[NCOLS + c];
  return NCOLS + 3;
}

int FixKelvinBreakAccounts::pack_restart(int i, double *buf)
{
  // first value: number of values of this fix for this atom, itself included
  buf[0] = NCOLS + 4;
  for (int c = 0; c < NCOLS; c++) buf[c + 1] = acc[i][c];
  const int valid = (kick_step == update->ntimestep);
  for (int c = 0; c < 3; c++) buf[NCOLS + 1 + c] = valid ? dvkick[i][c] : 0.0;
  return NCOLS + 4;
}

void FixKelvinBreakAccounts::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  for (int c = 0; c < NCOLS; c++) acc[nlocal][c] = extra[nlocal][m++];
  for (int c = 0; c < 3; c++) dvkick[nlocal][c] = extra[nlocal][m++];
}

int FixKelvinBreakAccounts::size_restart(int) { return NCOLS + 4; }
int FixKelvinBreakAccounts::maxsize_restart() { return NCOLS + 4; }

double FixKelvinBreakAccounts::memory_usage()
{
  return (double) atom->nmax * (NCOLS + 3) * sizeof(double) + (double) nmax_tmp * 6 * sizeof(double);
}
