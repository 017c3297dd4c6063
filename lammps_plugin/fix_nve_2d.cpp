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
}

void FixViscocrackNVE2D::initial_integrate(int)
{
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const int *mask = atom->mask, *type = atom->type;
  const double *rmass = atom->rmass, *mass = atom->mass;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double dtfm = dtf / (rmass ? rmass[i] : mass[type[i]]);
    v[i][0] += dtfm * f[i][0];
    v[i][1] += dtfm * f[i][1];
    x[i][0] += dtv * v[i][0];
    x[i][1] += dtv * v[i][1];
  }
}

void FixViscocrackNVE2D::final_integrate()
{
  double **v = atom->v, **f = atom->f;
  const int *mask = atom->mask, *type = atom->type;
  const double *rmass = atom->rmass, *mass = atom->mass;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double dtfm = dtf / (rmass ? rmass[i] : mass[type[i]]);
    v[i][0] += dtfm * f[i][0];
    v[i][1] += dtfm * f[i][1];
  }
}
