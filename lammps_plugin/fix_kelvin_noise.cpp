/* ----------------------------------------------------------------------
   viscocrack - fix kelvin/noise

   fix ID group kelvin/noise xi T seed [per step|step|white]

   A random force g_i on every atom of the group, new every time step, zero
   mean, independent between atoms, <g_i . g_i> = xi T (the paper's
   correlation, "per step", default), or xi T / dt ("white": the force of
   white noise of strength <g(t).g(t')> = xi T delta(t - t') averaged over a
   step).  Each component is Gaussian with variance 1/d of that (d = the
   dimension).  The numbers depend only on (seed, atom ID, step, component),
   so a run is the same on any number of ranks and after a restart.

   Global scalar: work done by the noise, sum over steps of dt g_i . v_i(n+1)
   (velocity Verlet: the force acts on the two half kicks around v(n+1); this
   includes the mean heating dt^2 <g^2>/(2m) of the kicks); under fix heun the
   same force g(n+1) enters both evaluations of step n -> n+1 and its work is
   dt g . (v(n) + v(n+1))/2.
------------------------------------------------------------------------- */

#include "fix_kelvin_noise.h"
#include "viscocrack_compat.h"

#include "fix_heun.h"
#include "kelvin_scheme.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

static inline uint64_t splitmix64(uint64_t x)
{
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

double FixKelvinNoise::gauss(uint64_t seed, uint64_t tag, uint64_t step, uint64_t comp)
{
  // a counter-based generator: hash the coordinates, Box-Muller on two uniforms
  uint64_t h = splitmix64(seed ^ splitmix64(tag ^ splitmix64(step ^ splitmix64(comp))));
  const uint64_t a = splitmix64(h), b = splitmix64(h ^ 0xD1B54A32D192ED03ULL);
  const double u1 = ((a >> 11) + 0.5) * (1.0 / 9007199254740992.0);    // (0, 1)
  const double u2 = (b >> 11) * (1.0 / 9007199254740992.0);            // [0, 1)
  return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}

/* ---------------------------------------------------------------------- */

FixKelvinNoise::FixKelvinNoise(LAMMPS *_lmp, int narg, char **arg) :
    Fix(_lmp, narg, arg), xi(0.0), temperature(0.0), sigma(0.0), seed(0),
    white(0), heun(nullptr), work(0.0), gamma(nullptr), nmax(0)
{
  if (narg < 6)
    error->all(FLERR, "Fix kelvin/noise needs: fix ID group kelvin/noise xi T seed [per step|white]");
  xi = utils::numeric(FLERR, arg[3], false, lmp);
  temperature = utils::numeric(FLERR, arg[4], false, lmp);
  const bigint s = utils::bnumeric(FLERR, arg[5], false, lmp);
  if (!(xi >= 0.0)) error->all(FLERR, "Fix kelvin/noise: xi = {} is out of range; need xi >= 0", arg[3]);
  if (!(temperature >= 0.0))
    error->all(FLERR, "Fix kelvin/noise: T = {} is out of range; need T >= 0", arg[4]);
  if (s <= 0) error->all(FLERR, "Fix kelvin/noise: seed = {} is out of range; need seed >= 1", arg[5]);
  seed = (uint64_t) s;
  int iarg = 6;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "per") == 0 && iarg + 1 < narg && strcmp(arg[iarg + 1], "step") == 0) {
      white = 0;
      iarg += 2;
    } else if (strcmp(arg[iarg], "step") == 0) {
      white = 0;
      iarg += 1;
    } else if (strcmp(arg[iarg], "white") == 0) {
      white = 1;
      iarg += 1;
    } else {
      error->all(FLERR, "Fix kelvin/noise: unknown keyword {}; allowed: 'per step' or 'white'", arg[iarg]);
    }
  }
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 1;
  restart_global = 1;
  nevery = 1;
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
}

FixKelvinNoise::~FixKelvinNoise()
{
  if (copymode) return;
  atom->delete_callback(id, Atom::GROW);
  memory->destroy(gamma);
}

int FixKelvinNoise::setmask()
{
  return POST_FORCE | END_OF_STEP;
}

void FixKelvinNoise::init()
{
  const int d = domain->dimension;
  const double var = xi * temperature / (white ? update->dt : 1.0);
  sigma = sqrt(var / d);
  heun = nullptr;
  for (auto f : vccompat::get_fix_list(modify))
    if (auto h = dynamic_cast<FixViscocrackHeun *>(f)) heun = h;
}

void FixKelvinNoise::setup(int vflag)
{
  // under Heun the setup force is the first evaluation of the next step (fix heun's
  // stage says so then, whichever of the two fixes sets up first)
  post_force(vflag);
}

/* ---------------------------------------------------------------------- */

void FixKelvinNoise::post_force(int)
{
  double **f = atom->f;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const int d = domain->dimension;
  // fix heun's end-of-step evaluation is the next step's first: it draws that step's
  // numbers, and the force of this step (booked in end_of_step) is the one drawn before
  const int offset = (heun && heun->stage() == KelvinScheme::HEUN_END) ? 1 : 0;
  const uint64_t step = (uint64_t) (update->ntimestep + offset);
  const int keep = (offset == 0);
  for (int i = 0; i < nlocal; i++) {
    if (keep) gamma[i][0] = gamma[i][1] = gamma[i][2] = 0.0;
    if (!(mask[i] & groupbit)) continue;
    for (int c = 0; c < d; c++) {
      const double g = sigma * gauss(seed, (uint64_t) tag[i], step, (uint64_t) c);
      f[i][c] += g;
      if (keep) gamma[i][c] = g;
    }
  }
}

void FixKelvinNoise::end_of_step()
{
  // work over the step: the impulse dt g acts around v(n+1) in velocity Verlet (two
  // half kicks) and over the whole step in Heun (mean of v(n) and v(n+1))
  double **v = atom->v;
  const int nlocal = atom->nlocal;
  double mine = 0.0, all = 0.0;
  for (int i = 0; i < nlocal; i++) {
    double u[3] = {v[i][0], v[i][1], v[i][2]};
    if (heun) {
      const double *v0 = heun->step_start_velocity(i);
      for (int c = 0; c < 3; c++) u[c] = 0.5 * (u[c] + v0[c]);
    }
    mine += gamma[i][0] * u[0] + gamma[i][1] * u[1] + gamma[i][2] * u[2];
  }
  MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  work += all * update->dt;
}

double FixKelvinNoise::compute_scalar()
{
  return work;
}

void FixKelvinNoise::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  double list[1] = {work};
  int size = sizeof(list);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 1, fp);
}

void FixKelvinNoise::restart(char *buf)
{
  work = ((double *) buf)[0];
}

void FixKelvinNoise::grow_arrays(int n)
{
  memory->grow(gamma, n, 3, "kelvin/noise:gamma");
  nmax = n;
}

double FixKelvinNoise::memory_usage()
{
  return (double) nmax * 3 * sizeof(double);
}
