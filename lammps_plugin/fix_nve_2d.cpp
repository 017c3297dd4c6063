/* ----------------------------------------------------------------------
   viscocrack - fix nve/2d

   fix ID group nve/2d [predict yes|no]

   The velocity-Verlet update of fix nve, on the x and y components only.  In
   a 2D scene whose forces have no z component (bond styles in the plane, no
   fix adding z forces) it gives the trajectory of fix nve + fix enforce2d
   bit for bit, in one pass over the atoms instead of three.

   predict yes: velocity Verlet evaluates the forces between its two half
   kicks, so a velocity-dependent force sees v(n+1/2), half a step late, and
   the scheme is of first order in dt.  The dashpots of bond style
   kelvin/break are given v(n+1/2) + dt/2 f(n)/m = v(n+1) + O(dt^2) instead,
   which makes it second order; atom->v stays the half-step velocity that
   every other fix expects.
------------------------------------------------------------------------- */

#include "fix_nve_2d.h"
#include "viscocrack_compat.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "comm.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

FixViscocrackNVE2D::FixViscocrackNVE2D(LAMMPS *_lmp, int narg, char **arg) :
    Fix(_lmp, narg, arg), dtv(0.0), dtf(0.0), predict(0), pv(nullptr), pv_step(-1)
{
  int iarg = 3;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "predict") == 0) {
      if (iarg + 1 >= narg) error->all(FLERR, "Fix nve/2d: keyword predict needs a value: yes or no");
      if (strcmp(arg[iarg + 1], "yes") == 0) predict = 1;
      else if (strcmp(arg[iarg + 1], "no") == 0) predict = 0;
      else error->all(FLERR, "Fix nve/2d: predict = {} is not allowed; use yes or no", arg[iarg + 1]);
      iarg += 2;
    } else
      error->all(FLERR, "Fix nve/2d: unknown keyword {} (allowed: predict yes|no)", arg[iarg]);
  }
  if (domain->dimension != 2) error->all(FLERR, "Fix nve/2d requires dimension 2");
  time_integrate = 1;
  if (predict) {
    comm_forward = 4;
    maxexchange = 4;
    create_attribute = 1;
    grow_arrays(atom->nmax);
    atom->add_callback(Atom::GROW);
  }
}

FixViscocrackNVE2D::~FixViscocrackNVE2D()
{
  if (copymode) return;
  if (predict) atom->delete_callback(id, Atom::GROW);
  memory->destroy(pv);
}

int FixViscocrackNVE2D::setmask()
{
  return INITIAL_INTEGRATE | FINAL_INTEGRATE | (predict ? PRE_FORCE : 0);
}

void FixViscocrackNVE2D::init()
{
  reset_dt();
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Fix nve/2d does not support run_style respa");
  if (!predict) return;
  // atoms outside the group keep the velocity they have when this fix predicts: a fix
  // that sets velocities later in initial_integrate would leave theirs a step behind;
  // and the books and the window follow one prediction
  int after = 0;
  for (auto f : vccompat::get_fix_list(modify)) {
    if (f == this) {
      after = 1;
      continue;
    }
    if (dynamic_cast<FixViscocrackNVE2D *>(f))
      error->all(FLERR, "Fix nve/2d predict yes: fix {} is a second fix nve/2d; with predict "
                        "yes it must be the only one", f->id);
    if (after && f->time_integrate)
      error->all(FLERR, "Fix nve/2d predict yes: fix {} ({}) integrates atoms and is defined "
                        "after it; define it before, so that the prediction sees the velocities "
                        "it sets", f->id, f->style);
  }
}

void FixViscocrackNVE2D::reset_dt()
{
  dtv = update->dt;
  dtf = 0.5 * update->dt * force->ftm2v;
  dtfm_type.assign(atom->ntypes + 1, 0.0);
  if (atom->mass)
    for (int t = 1; t <= atom->ntypes; t++)
      if (atom->mass_setflag[t]) dtfm_type[t] = dtf / atom->mass[t];
}

namespace {
// per-atom arrays are contiguous blocks behind their row pointers
struct dbl3_t { double x, y, z; };
struct pred_t { double ux, uy, ddx, ddy; };
}    // namespace

// half kick of v, with DRIFT the drift of x that follows it, and with PREDICT the
// velocity at the end of the step to first order, v(n+1/2) + dt/2 f(n)/m
template <int RMASS, int DRIFT, int PREDICT> void FixViscocrackNVE2D::kick()
{
  const int nlocal = atom->nlocal;
  if (nlocal == 0) return;
  auto *const x = (dbl3_t *) atom->x[0];
  auto *const v = (dbl3_t *) atom->v[0];
  const auto *const f = (const dbl3_t *) atom->f[0];
  const int *mask = atom->mask, *type = atom->type;
  const double *rmass = atom->rmass;
  const double *dtfm_t = dtfm_type.data();
  auto *const p = PREDICT ? (pred_t *) pv[0] : nullptr;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) {
      if (PREDICT) p[i] = {v[i].x, v[i].y, 0.0, 0.0};    // moved by others (grips)
      continue;
    }
    const double dtfm = RMASS ? dtf / rmass[i] : dtfm_t[type[i]];
    v[i].x += dtfm * f[i].x;
    v[i].y += dtfm * f[i].y;
    if (DRIFT) {
      x[i].x += dtv * v[i].x;
      x[i].y += dtv * v[i].y;
    }
    if (PREDICT) {
      const double ddx = dtfm * f[i].x, ddy = dtfm * f[i].y;
      p[i] = {v[i].x + ddx, v[i].y + ddy, ddx, ddy};
    }
  }
}

void FixViscocrackNVE2D::initial_integrate(int)
{
  if (predict) {
    if (atom->rmass) kick<1, 1, 1>(); else kick<0, 1, 1>();
    pv_step = update->ntimestep;
  } else {
    if (atom->rmass) kick<1, 1, 0>(); else kick<0, 1, 0>();
  }
}

void FixViscocrackNVE2D::pre_force(int)
{
  // the ghosts' predictions, after the atoms have migrated and the ghosts are rebuilt
  if (pv_step == update->ntimestep) vccompat::forward_comm(comm, this);
}

void FixViscocrackNVE2D::final_integrate()
{
  if (atom->rmass) kick<1, 0, 0>(); else kick<0, 0, 0>();
}

double **FixViscocrackNVE2D::predicted() const
{
  // a step of a run (not its setup, not a minimization after a run ended at this step)
  return (predict && pv_step == update->ntimestep && !update->setupflag &&
          update->whichflag == 1)
      ? pv
      : nullptr;
}

void FixViscocrackNVE2D::rest(int i)
{
  if (predict) pv[i][0] = pv[i][1] = pv[i][2] = pv[i][3] = 0.0;
}

/* ---------------------------------------------------------------------- */

void FixViscocrackNVE2D::grow_arrays(int nmax)
{
  memory->grow(pv, nmax, 4, "nve/2d:pv");
}

void FixViscocrackNVE2D::set_arrays(int i)
{
  // an atom created in a step (fix deposit ...): its own velocity, no change
  double **v = atom->v;
  pv[i][0] = v[i][0];
  pv[i][1] = v[i][1];
  pv[i][2] = pv[i][3] = 0.0;
}

void FixViscocrackNVE2D::copy_arrays(int i, int j, int)
{
  for (int c = 0; c < 4; c++) pv[j][c] = pv[i][c];
}

int FixViscocrackNVE2D::pack_exchange(int i, double *buf)
{
  for (int c = 0; c < 4; c++) buf[c] = pv[i][c];
  return 4;
}

int FixViscocrackNVE2D::unpack_exchange(int nlocal, double *buf)
{
  for (int c = 0; c < 4; c++) pv[nlocal][c] = buf[c];
  return 4;
}

int FixViscocrackNVE2D::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  int m = 0;
  for (int k = 0; k < n; k++)
    for (int c = 0; c < 4; c++) buf[m++] = pv[list[k]][c];
  return m;
}

void FixViscocrackNVE2D::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int c = 0; c < 4; c++) pv[i][c] = buf[m++];
}

double FixViscocrackNVE2D::memory_usage()
{
  return predict ? (double) atom->nmax * 4 * sizeof(double) : 0.0;
}
