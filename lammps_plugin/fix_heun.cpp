/* ----------------------------------------------------------------------
   viscocrack - fix heun

   fix ID group heun

   One LAMMPS step is one step of Heun's method on x' = v, v' = f(x, v)/m:
     predictor  x* = x + dt v,  v* = v + dt f(x, v)/m          (initial_integrate)
     LAMMPS evaluates f* = f(x*, v*)                            (its force call)
     corrector  x' = x + dt/2 (v + v*),  v' = v + dt/2 (f + f*)/m
     and this fix evaluates f(x', v') for the next step         (final_integrate)
   so both evaluations see full-step velocities and the step costs two force
   evaluations, as in the paper.  kelvin/break bonds are tested for breaking at
   both evaluations.  The second evaluation computes pair, bond, angle, dihedral
   and improper forces and applies the post_force of every other fix, so forces
   of fixes (setforce, addforce, noise) enter both evaluations with weight dt/2.
------------------------------------------------------------------------- */

#include "fix_heun.h"
#include "viscocrack_compat.h"

#include "kelvin_scheme.h"

#include "angle.h"
#include "bond.h"
#include "dihedral.h"
#include "improper.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "pair.h"
#include "update.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ---------------------------------------------------------------------- */

FixViscocrackHeun::FixViscocrackHeun(LAMMPS *_lmp, int narg, char **arg) :
    Fix(_lmp, narg, arg), dtv(0.0), dtf(0.0), store(nullptr), stage_(KelvinScheme::HEUN_END)
{
  if (narg != 3) error->all(FLERR, "Fix heun takes no arguments after the group");
  time_integrate = 1;
  maxexchange = 6;
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
}

FixViscocrackHeun::~FixViscocrackHeun()
{
  if (copymode) return;
  atom->delete_callback(id, Atom::GROW);
  memory->destroy(store);
}

int FixViscocrackHeun::setmask()
{
  return INITIAL_INTEGRATE | FINAL_INTEGRATE;
}

/* ---------------------------------------------------------------------- */

void FixViscocrackHeun::init()
{
  dtv = update->dt;
  dtf = update->dt * force->ftm2v;
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Fix heun does not support run_style respa");
  if (force->kspace) error->all(FLERR, "Fix heun does not support kspace styles");
  if (vccompat::get_fix_by_style(modify, "^heun$").size() > 1)
    error->all(FLERR, "Fix heun: only one fix heun is allowed (its second force evaluation "
                      "is for all atoms)");
  // Heun needs every force at both evaluations of a step: no other integrator may move
  // atoms between them
  for (auto &f : vccompat::get_fix_list(modify))
    if (f != this && f->time_integrate)
      error->all(FLERR, "Fix heun: fix {} ({}) also integrates atoms; fix heun must be the "
                        "only integrator (leave atoms held still out of its group instead)",
                 f->id, f->style);
  // forces added by fixes in post_force are applied at the second evaluation too
  force_fixes.clear();
  for (auto &f : vccompat::get_fix_list(modify))
    if (f != this && (modify->fmask[modify->find_fix(f->id)] & POST_FORCE) &&
        strcmp(f->style, "KELVIN/BREAK/ACCOUNTS") != 0)
      force_fixes.push_back(f);
}

void FixViscocrackHeun::reset_dt()
{
  dtv = update->dt;
  dtf = update->dt * force->ftm2v;
}

void FixViscocrackHeun::setup(int)
{
  // the setup evaluation is at the end of the last step: the next step's first
  stage_ = KelvinScheme::HEUN_END;
}

void FixViscocrackHeun::post_run()
{
  stage_ = KelvinScheme::HEUN_END;
}

/* ---------------------------------------------------------------------- */

void FixViscocrackHeun::initial_integrate(int)
{
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const double *rmass = atom->rmass, *mass = atom->mass;
  const int *type = atom->type, *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double dtfm = dtf / (rmass ? rmass[i] : mass[type[i]]);
    double *s = store[i];
    for (int c = 0; c < 3; c++) {
      s[c] = v[i][c];
      s[3 + c] = f[i][c];
      x[i][c] += dtv * v[i][c];
      v[i][c] += dtfm * f[i][c];
    }
  }
  stage_ = KelvinScheme::HEUN_PREDICTOR;
}

void FixViscocrackHeun::final_integrate()
{
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const double *rmass = atom->rmass, *mass = atom->mass;
  const int *type = atom->type, *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const double hdtv = 0.5 * dtv;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double hdtfm = 0.5 * dtf / (rmass ? rmass[i] : mass[type[i]]);
    // x' = x + dt/2 (v + v*) written from x* = x + dt v, because reneighboring between
    // the two halves may have wrapped x* into the periodic box
    const double *s = store[i];
    for (int c = 0; c < 3; c++) {
      x[i][c] += hdtv * (v[i][c] - s[c]);
      v[i][c] = s[c] + hdtfm * (s[3 + c] + f[i][c]);
    }
  }
  evaluate_forces();
}

/* ----------------------------------------------------------------------
   f(x', v') for the next step, with the energy/virial flags LAMMPS chose for
   this step, so thermo, stress and energy outputs describe (x', v')
------------------------------------------------------------------------- */

void FixViscocrackHeun::evaluate_forces()
{
  const bigint step = update->ntimestep;
  int eflag = 0, vflag = 0;
  if (update->eflag_global == step) eflag |= ENERGY_GLOBAL;
  if (update->eflag_atom == step) eflag |= ENERGY_ATOM;
  if (update->vflag_global == step) vflag |= VIRIAL_PAIR;
  if (update->vflag_atom == step) vflag |= VIRIAL_ATOM;

  comm->forward_comm();
  const int nall = atom->nlocal + (force->newton ? atom->nghost : 0);
  double **f = atom->f;
  for (int i = 0; i < nall; i++) f[i][0] = f[i][1] = f[i][2] = 0.0;

  // this evaluation is the next step's first: the bond books it with that step, the
  // noise draws that step's numbers
  stage_ = KelvinScheme::HEUN_END;
  if (force->pair && force->pair->compute_flag) force->pair->compute(eflag, vflag);
  if (force->bond) force->bond->compute(eflag, vflag);
  if (force->angle) force->angle->compute(eflag, vflag);
  if (force->dihedral) force->dihedral->compute(eflag, vflag);
  if (force->improper) force->improper->compute(eflag, vflag);
  if (force->newton) comm->reverse_comm();
  for (auto f : force_fixes) f->post_force(vflag);
}

/* ---------------------------------------------------------------------- */

void FixViscocrackHeun::grow_arrays(int nmax)
{
  memory->grow(store, nmax, 6, "heun:store");
}

void FixViscocrackHeun::copy_arrays(int i, int j, int)
{
  for (int c = 0; c < 6; c++) store[j][c] = store[i][c];
}

int FixViscocrackHeun::pack_exchange(int i, double *buf)
{
  for (int c = 0; c < 6; c++) buf[c] = store[i][c];
  return 6;
}

int FixViscocrackHeun::unpack_exchange(int nlocal, double *buf)
{
  for (int c = 0; c < 6; c++) store[nlocal][c] = buf[c];
  return 6;
}

double FixViscocrackHeun::memory_usage()
{
  return (double) atom->nmax * 6 * sizeof(double);
}
