/* ----------------------------------------------------------------------
   viscocrack - fix nve/2d

   fix ID group nve/2d

   The velocity-Verlet update of fix nve, on the x and y components only.  In
   a 2D scene whose forces have no z component (bond styles in the plane, no
   fix adding z forces) it gives the trajectory of fix nve + fix enforce2d
   bit for bit, in one pass over the atoms instead of three.
------------------------------------------------------------------------- */

#include "fix_nve_2d.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

FixViscocrackNVE2D::FixViscocrackNVE2D(LAMMPS *_lmp, int narg, char **arg) :
    Fix(_lmp, narg, arg), dtv(0.0), dtf(0.0)
{
  if (narg != 3) error->all(FLERR, "Fix nve/2d takes no arguments after the group");
  if (domain->dimension != 2) error->all(FLERR, "Fix nve/2d requires dimension 2");
  time_integrate = 1;
}

int FixViscocrackNVE2D::setmask()
{
  return INITIAL_INTEGRATE | FINAL_INTEGRATE;
}

void FixViscocrackNVE2D::init()
{
  reset_dt();
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Fix nve/2d does not support run_style respa");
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
}    // namespace

// half kick of v, and with DRIFT the drift of x that follows it
template <int RMASS, int DRIFT> void FixViscocrackNVE2D::kick()
{
  const int nlocal = atom->nlocal;
  if (nlocal == 0) return;
  auto *const x = (dbl3_t *) atom->x[0];
  auto *const v = (dbl3_t *) atom->v[0];
  const auto *const f = (const dbl3_t *) atom->f[0];
  const int *mask = atom->mask, *type = atom->type;
  const double *rmass = atom->rmass;
  const double *dtfm_t = dtfm_type.data();
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double dtfm = RMASS ? dtf / rmass[i] : dtfm_t[type[i]];
    v[i].x += dtfm * f[i].x;
    v[i].y += dtfm * f[i].y;
    if (DRIFT) {
      x[i].x += dtv * v[i].x;
      x[i].y += dtv * v[i].y;
    }
  }
}

void FixViscocrackNVE2D::initial_integrate(int)
{
  if (atom->rmass) kick<1, 1>(); else kick<0, 1>();
}

void FixViscocrackNVE2D::final_integrate()
{
  if (atom->rmass) kick<1, 0>(); else kick<0, 0>();
}
