/* ----------------------------------------------------------------------
   viscocrack - internal fix KELVIN/BREAK/ACCOUNTS (see the header)
------------------------------------------------------------------------- */

#include "fix_kelvin_break_accounts.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

/* ---------------------------------------------------------------------- */

FixKelvinBreakAccounts::FixKelvinBreakAccounts(LAMMPS *_lmp, int narg, char **arg) :
    Fix(_lmp, narg, arg), acc(nullptr), halfstep_restore(1), dvkick(nullptr), vsave(nullptr),
    nmax_vsave(0), kick_step(-1), swapped(0)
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

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);

  for (int i = 0; i < atom->nmax; i++) set_arrays(i);
}

/* ---------------------------------------------------------------------- */

FixKelvinBreakAccounts::~FixKelvinBreakAccounts()
{
  if (copymode) return;
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(acc);
  memory->destroy(dvkick);
  memory->destroy(vsave);
}

/* ---------------------------------------------------------------------- */

int FixKelvinBreakAccounts::setmask()
{
  return PRE_FORCE | POST_FORCE;
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakAccounts::init()
{
  array_atom = acc;
}

/* ----------------------------------------------------------------------
   with newton_bond on, bonds add to ghost rows; those are summed into
   their owners after every force evaluation and then cleared
------------------------------------------------------------------------- */

void FixKelvinBreakAccounts::clear_ghosts()
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  for (int i = nlocal; i < nall; i++)
    for (int j = 0; j < NCOLS; j++) acc[i][j] = 0.0;
}

void FixKelvinBreakAccounts::pre_force(int) { clear_ghosts(); }

void FixKelvinBreakAccounts::setup_pre_force(int)
{
  clear_ghosts();
  swapped = 0;
  if (!halfstep_restore || kick_step != update->ntimestep) return;

  // dashpots of the setup evaluation see v(n) - dv = v(n-1/2), as in the step that made f(n)
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  if (atom->nmax > nmax_vsave) {
    memory->destroy(vsave);
    nmax_vsave = atom->nmax;
    memory->create(vsave, nmax_vsave, 3, "kelvin/break/accounts:vsave");
  }
  double **v = atom->v;
  for (int i = 0; i < nall; i++)
    for (int c = 0; c < 3; c++) vsave[i][c] = v[i][c];
  for (int i = 0; i < nlocal; i++)
    for (int c = 0; c < 3; c++) v[i][c] -= dvkick[i][c];
  comm->forward_comm(this);
  swapped = 1;
}

void FixKelvinBreakAccounts::setup(int vflag)
{
  if (swapped) {
    double **v = atom->v;
    const int nall = atom->nlocal + atom->nghost;
    for (int i = 0; i < nall; i++)
      for (int c = 0; c < 3; c++) v[i][c] = vsave[i][c];
    swapped = 0;
  }
  if (force->newton_bond) comm->reverse_comm(this);
  clear_ghosts();
  // a run continuing from the step the last evaluation was made at (same process or
  // restart) already holds that evaluation's pending half step
  end_of_step_books(kick_step == update->ntimestep);
  (void) vflag;
}

/* ----------------------------------------------------------------------
   Velocity Verlet with dashpots evaluated at u_k = v(k-1/2) changes the kinetic
   energy by exactly -dt/4 sum_k u_k.C.(v(k-1/2) + 2 v(k) + v(k+1/2)).  To second
   order in dt this is  dt/4 P_0 + dt sum_{0<k<n} P_k + 3 dt/4 P_n  at step n, with
   P_k = u_k.C.u_k the power of evaluation k: 3/4 of each evaluation is booked at
   once and 1/4 at the next one; the setup evaluation of a fresh run books 1/4.
   (Booking P_k dt at once leaves an O(dt) error (P_0 - P_n) dt/4 in the balance.)
------------------------------------------------------------------------- */

void FixKelvinBreakAccounts::end_of_step_books(int continuation)
{
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    double *a = acc[i];
    if (!update->setupflag) {
      a[HEAT] += a[HEAT_PENDING] + 0.75 * a[HEAT_NEW];
      a[HEAT_PENDING] = 0.25 * a[HEAT_NEW];
    } else if (!continuation) {
      a[HEAT_PENDING] = 0.25 * a[HEAT_NEW];
    }
    a[HEAT_NEW] = 0.0;
  }
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakAccounts::store_kick(double **dst, int nlocal)
{
  // the last half kick of velocity Verlet: dv = dt f / (2 m), f the total force
  double **f = atom->f;
  const double *rmass = atom->rmass;
  const double *mass = atom->mass;
  const int *type = atom->type;
  const double h = 0.5 * update->dt * force->ftm2v;
  for (int i = 0; i < nlocal; i++) {
    const double m = rmass ? rmass[i] : mass[type[i]];
    for (int c = 0; c < 3; c++) dst[i][c] = h * f[i][c] / m;
  }
}

void FixKelvinBreakAccounts::post_run()
{
  store_kick(dvkick, atom->nlocal);
  kick_step = update->ntimestep;
}

void FixKelvinBreakAccounts::write_restart(FILE *fp)
{
  // per-atom kicks are packed from the current forces, valid at this step
  double list[1] = {(double) update->ntimestep};
  int size = sizeof(list);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 1, fp);
}

void FixKelvinBreakAccounts::restart(char *buf)
{
  auto list = (double *) buf;
  kick_step = (bigint) list[0];
}

int FixKelvinBreakAccounts::pack_forward_comm(int n, int *list, double *buf, int /*pbc_flag*/,
                                              int * /*pbc*/)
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

void FixKelvinBreakAccounts::post_force(int)
{
  if (force->newton_bond) comm->reverse_comm(this);
  clear_ghosts();
  end_of_step_books(0);
}

/* ---------------------------------------------------------------------- */

int FixKelvinBreakAccounts::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  const int last = first + n;
  for (int i = first; i < last; i++)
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

void FixKelvinBreakAccounts::copy_arrays(int i, int j, int /*delflag*/)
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
  // the kick of the step being written (f is this step's total force)
  double **f = atom->f;
  const double m = atom->rmass ? atom->rmass[i] : atom->mass[atom->type[i]];
  const double h = 0.5 * update->dt * force->ftm2v / m;
  for (int c = 0; c < 3; c++) buf[NCOLS + 1 + c] = h * f[i][c];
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
  return (double) atom->nmax * (NCOLS + 3) * sizeof(double) + (double) nmax_vsave * 3 * sizeof(double);
}
