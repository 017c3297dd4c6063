/* ----------------------------------------------------------------------
   viscocrack - internal fix KELVIN/BREAK/ACCOUNTS (see the header)
------------------------------------------------------------------------- */

#include "fix_kelvin_break_accounts.h"
#include "viscocrack_compat.h"

#include "fix_heun.h"
#include "fix_nve_2d.h"
#include "kelvin_scheme.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "output.h"
#include "update.h"

#include <cmath>
#include <cstring>
#include <vector>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ---------------------------------------------------------------------- */

// values per atom that migrate (and go into restart files): heat, heat_last,
// broken[2], dvkick[3]
static constexpr int NPACK = 7;
// values per ghost summed into its owner: heat, heat_last, broken[2]
static constexpr int NREVERSE = 4;
// first value of the global restart data since the format that keeps the time
static constexpr double RESTART_FORMAT2 = -1000002.0;
// ... and since the format that keeps the last forces of the crossing breaks (kicks)
static constexpr double RESTART_FORMAT3 = -1000003.0;
static constexpr int NKICK = 5;

FixKelvinBreakAccounts::FixKelvinBreakAccounts(LAMMPS *_lmp, int narg, char **arg) :
    Fix(_lmp, narg, arg), heat(nullptr), heat_last(nullptr), broken(nullptr), heun(nullptr), verlet(nullptr), fresh_setup(0),
    pending_weight(0.0), retired{0.0, 0.0, 0.0}, dvkick(nullptr), vtmp(nullptr), vsave(nullptr), nmax_tmp(0),
    kick_step(-1), kicks_step(-1), kicks_global(0), swapped(0), capture(0), continuation(0),
    ghosts_dirty(0), broke_here(0),
    partial_topology(0)
{
  if (narg != 3) error->all(FLERR, "Fix KELVIN/BREAK/ACCOUNTS takes no arguments");
  restart_global = 1;
  restart_peratom = 1;
  maxexchange = NPACK;
  comm_reverse = NREVERSE;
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
  memory->destroy(heat);
  memory->destroy(heat_last);
  memory->destroy(broken);
  memory->destroy(dvkick);
  memory->destroy(vtmp);
  memory->destroy(vsave);
}

int FixKelvinBreakAccounts::setmask()
{
  int mask = PRE_EXCHANGE | POST_NEIGHBOR | PRE_FORCE | POST_FORCE | END_OF_STEP |
      MIN_PRE_EXCHANGE | MIN_PRE_NEIGHBOR | MIN_POST_FORCE;
#if !VISCOCRACK_HAVE_BOND_PARTIAL
  mask |= PRE_NEIGHBOR;    // switch to the partial bond topology after the first break
#endif
  return mask;
}

void FixKelvinBreakAccounts::init()
{
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Bond style kelvin/break does not support run_style respa");
  heun = nullptr;
  verlet = nullptr;
  for (auto f : vccompat::get_fix_list(modify)) {
    if (auto h = dynamic_cast<FixViscocrackHeun *>(f)) heun = h;
    // (with predict yes the only one: FixViscocrackNVE2D::init)
    if (auto g = dynamic_cast<FixViscocrackNVE2D *>(f)) verlet = g;
  }
  // LAMMPS picks the topology builder at init (partial if a broken bond exists)
  broke_here = partial_topology = 0;
}

int FixKelvinBreakAccounts::stage() const
{
  if (heun) return heun->stage();
  return (verlet && verlet->predicts()) ? KelvinScheme::VERLET_PREDICT : KelvinScheme::VERLET;
}

int FixKelvinBreakAccounts::first_after_fresh_setup() const
{
  return fresh_setup && !update->setupflag;
}

double **FixKelvinBreakAccounts::prediction() const
{
  return verlet ? verlet->predicted() : nullptr;
}

FixViscocrackNVE2D *FixKelvinBreakAccounts::predictor() const
{
  return (verlet && verlet->predicts()) ? verlet : nullptr;
}

/* ----------------------------------------------------------------------
   the break hook: half of what the bond takes away to each of its atoms
------------------------------------------------------------------------- */

void FixKelvinBreakAccounts::bond_broken(const KelvinBreakRecord &b)
{
  const int nlocal = atom->nlocal;
  const int newton_bond = force->newton_bond;
  for (int i : {b.i1, b.i2}) {
    if (newton_bond || i < nlocal) {
      broken[i][0] += 0.5 * b.energy;
      heat[i] += 0.5 * b.heat;
      broken[i][1] += 1.0;
    }
  }
  ghosts_dirty = 1;
  broke_here = 1;

  if (!b.record || (b.flo[0] == 0.0 && b.flo[1] == 0.0 && b.flo[2] == 0.0)) return;
  if (kicks_step != update->ntimestep || kicks_global) kicks.clear();
  kicks_step = update->ntimestep;
  kicks_global = 0;
  kicks.insert(kicks.end(), {(double) b.lo, (double) b.hi, b.flo[0], b.flo[1], b.flo[2]});
}

/* ----------------------------------------------------------------------
   the setup evaluation of a continued run (continuation) repeats the last
   evaluation of the step it starts at, but the bonds that broke at their
   crossing in that step are gone: their weighted last force, which drove
   the step's second half kick, must drive the first half kick of the next
   step too, as it did in the uninterrupted run
------------------------------------------------------------------------- */

void FixKelvinBreakAccounts::share_kicks()
{
  // shared at this step already (by a restart file or a setup): the same on every rank; a
  // rank's own kicks_global of an earlier step is not, as breaks reset it on their rank
  if (kicks_global && kicks_step == update->ntimestep) return;
  const int nmine = (kicks_step == update->ntimestep) ? (int) kicks.size() : 0;
  std::vector<int> counts(comm->nprocs), displs(comm->nprocs, 0);
  MPI_Allgather(&nmine, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
  int nall = 0;
  for (int p = 0; p < comm->nprocs; p++) {
    displs[p] = nall;
    nall += counts[p];
  }
  std::vector<double> all(nall);
  MPI_Allgatherv(kicks.data(), nmine, MPI_DOUBLE, all.data(), counts.data(), displs.data(),
                 MPI_DOUBLE, world);
  kicks.swap(all);
  kicks_step = update->ntimestep;
  kicks_global = 1;
}

void FixKelvinBreakAccounts::add_kicks()
{
  if (kicks_step != update->ntimestep) return;
  double **f = atom->f;
  const int nlocal = atom->nlocal;
  for (std::size_t m = 0; m + NKICK <= kicks.size(); m += NKICK) {
    const int ilo = atom->map((tagint) kicks[m]), ihi = atom->map((tagint) kicks[m + 1]);
    for (int c = 0; c < 3; c++) {
      if (ilo >= 0 && ilo < nlocal) f[ilo][c] += kicks[m + 2 + c];
      if (ihi >= 0 && ihi < nlocal) f[ihi][c] -= kicks[m + 2 + c];
    }
  }
}

/* ----------------------------------------------------------------------
   a force evaluation starts: heat_last will hold its dashpot work only
------------------------------------------------------------------------- */

void FixKelvinBreakAccounts::retire(int i)
{
  for (int c = 0; c < NPUBLIC; c++) retired[c] += value(i, c);
  set_arrays(i);
}

void FixKelvinBreakAccounts::begin_evaluation()
{
  clear_last();
  ghosts_dirty = 1;
}

void FixKelvinBreakAccounts::end_evaluation()
{
  const int nall = atom->nlocal + atom->nghost;
  for (int i = 0; i < nall; i++) heat[i] += heat_last[i];
  if (!update->setupflag) fresh_setup = 0;
}

/* ----------------------------------------------------------------------
   Ghost rows collect newton_bond contributions (bond loop, seed cuts).  The
   ghosts of one neighbor build stay the same atoms until the next one, so the
   rows are summed into their owners only when the books are read, before atoms
   migrate, and at the end of a run -- not every step.  They are zero from each
   build and after every collection.
------------------------------------------------------------------------- */

void FixKelvinBreakAccounts::clear_ghosts()
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  for (int i = nlocal; i < nall; i++) {
    heat[i] = heat_last[i] = 0.0;
    broken[i][0] = broken[i][1] = 0.0;
  }
}

void FixKelvinBreakAccounts::collect_ghosts()
{
  if (!ghosts_dirty) return;
  if (force->newton_bond) vccompat::reverse_comm(comm, this);
  clear_ghosts();
  ghosts_dirty = 0;
}

void FixKelvinBreakAccounts::clear_last()
{
  const int nall = atom->nlocal + atom->nghost;
  if (nall > 0) memset(heat_last, 0, sizeof(double) * nall);
}

void FixKelvinBreakAccounts::setup_pre_exchange() { collect_ghosts(); }
void FixKelvinBreakAccounts::pre_exchange() { collect_ghosts(); }
void FixKelvinBreakAccounts::min_pre_exchange() { collect_ghosts(); }
void FixKelvinBreakAccounts::setup_post_neighbor() { clear_ghosts(); }
void FixKelvinBreakAccounts::post_neighbor() { clear_ghosts(); }
// the minimizer calls no post_neighbor hooks
void FixKelvinBreakAccounts::setup_pre_neighbor() { clear_ghosts(); }
void FixKelvinBreakAccounts::pre_neighbor() { switch_topology(); }
void FixKelvinBreakAccounts::min_pre_neighbor()
{
  clear_ghosts();
  switch_topology();
}

/* ----------------------------------------------------------------------
   LAMMPS before 4 May 2022 (no Bond::partial_flag): once a bond has broken
   anywhere, the next neighbor build uses the topology builder that skips
   broken bonds, so their atoms may fly apart (collective: every rank calls
   its pre_neighbor)
------------------------------------------------------------------------- */

void FixKelvinBreakAccounts::switch_topology()
{
#if !VISCOCRACK_HAVE_BOND_PARTIAL
  if (partial_topology) return;
  int any = 0;
  MPI_Allreduce(&broke_here, &any, 1, MPI_INT, MPI_MAX, world);
  if (!any) return;
  vccompat::use_partial_bond_topology(lmp);
  partial_topology = 1;
  if (comm->me == 0)
    utils::logmesg(lmp, "bond style kelvin/break: bonds broke; the bond topology now skips "
                        "broken bonds (LAMMPS before 4 May 2022 has no Bond::partial_flag)\n");
#endif
}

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

/* ----------------------------------------------------------------------
   Velocity Verlet with dashpots evaluated at u_k = v(k-1/2) changes the kinetic
   energy by exactly -dt/4 sum_k u_k.C.(v(k-1/2) + 2 v(k) + v(k+1/2)).  To second
   order in dt this is  dt/4 P_0 + dt sum_{0<k<n} P_k + 3 dt/4 P_n  at step n, with
   P_k = u_k.C.u_k the power of evaluation k: 3/4 of each evaluation is booked at
   once and 1/4 at the next one; the setup evaluation of a fresh run books 1/4.
   (Booking P_k dt at once leaves an O(dt) error (P_0 - P_n) dt/4 in the balance.)
   The sum telescopes: heat holds every evaluation whole, heat_last the latest,
   and the books are heat - heat_last/4, so no pass over the atoms is needed per
   step beyond clearing heat_last.
   Heun: each of the two evaluations of a step has weight dt/2 (KelvinScheme) and is
   booked whole; the evaluation at the end of a step (x', v') is the first one of the
   next step, so it stays pending (weight 1) until that step.
------------------------------------------------------------------------- */

void FixKelvinBreakAccounts::setup_pre_force(int)
{
  swapped = 0;
  ghosts_dirty = 1;
  const int nlocal = atom->nlocal;
  // (the same scheme too: a run that goes on with another integrator, e.g. predict yes
  // after predict no, starts afresh, its books dropping what the other one left pending)
  continuation = update->whichflag == 1 && !heun && kick_step == update->ntimestep &&
      pending_weight == KelvinScheme::pending_weight(stage());
  if (!continuation) {
    // a fresh start: what the last evaluation still had pending is dropped
    for (int i = 0; i < nlocal; i++) heat[i] -= pending_weight * heat_last[i];
  }
  pending_weight = 0.0;
  if (continuation) {
    // the last evaluation's heat, pending from here as before the run ended (the setup
    // evaluation repeats it, without the bonds that broke in it); vtmp is free until
    // the next post_force
    grow_tmp();
    for (int i = 0; i < nlocal; i++) vtmp[i][0] = heat_last[i];
  }
  clear_last();
  if (!continuation) return;
  share_kicks();

  // dashpots of the setup evaluation see v(n) - dv = v(n-1/2), as in the step that made f(n)
  double **v = atom->v;
  const int nall = nlocal + atom->nghost;
  for (int i = 0; i < nall; i++)
    for (int c = 0; c < 3; c++) vsave[i][c] = v[i][c];
  for (int i = 0; i < nlocal; i++)
    for (int c = 0; c < 3; c++) v[i][c] -= dvkick[i][c];
  vccompat::forward_comm(comm, this);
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
  if (continuation) add_kicks();
  fresh_setup = !continuation;
  if (heun) {
    // the setup evaluation is the first of the next step, booked at its end
    pending_weight = KelvinScheme::pending_weight(KelvinScheme::HEUN_END);
    return;
  }
  const int nall = atom->nlocal + atom->nghost;
  if (continuation) {
    // the setup evaluation repeats the last one of the previous run, whose 1/4 is
    // still pending: book none of it again, and keep that one's heat_last (ghost rows
    // were summed into their owners before it was saved)
    for (int i = 0; i < nall; i++) heat[i] -= heat_last[i];
    const int nlocal = atom->nlocal;
    for (int i = 0; i < nlocal; i++) heat_last[i] = vtmp[i][0];
    for (int i = nlocal; i < nall; i++) heat_last[i] = 0.0;
  } else {
    // the setup evaluation of a fresh run books what is pending after it (Verlet 1/4,
    // predicted Verlet 1/2) until the first step's evaluation (at step 0 no work has been
    // done yet)
    const double now = 1.0 - KelvinScheme::pending_weight(stage());
    for (int i = 0; i < nall; i++) heat[i] -= now * heat_last[i];
  }
  pending_weight = KelvinScheme::pending_weight(stage());
}

void FixKelvinBreakAccounts::pre_force(int)
{
  // cuts of the seed before the force evaluation may book on ghosts
  ghosts_dirty = 1;
}

void FixKelvinBreakAccounts::post_force(int)
{
  // last step of the run, or a restart will be written: record the half kick
  const bigint step = update->ntimestep;
  capture = !heun && (step == update->laststep ||
                           (output->restart_flag && step == output->next_restart));
  if (capture) {
    // the velocities this step's evaluation gave the dashpots: the setup of a continued
    // run gives them again
    grow_tmp();
    double **v = atom->v, **pv = prediction();
    for (int i = 0; i < atom->nlocal; i++) {
      for (int c = 0; c < 3; c++) vtmp[i][c] = v[i][c];
      if (pv) vtmp[i][0] = pv[i][0], vtmp[i][1] = pv[i][1];
    }
  }
}

void FixKelvinBreakAccounts::end_of_step()
{
  const bigint step = update->ntimestep;
  // after fix heun's second evaluation too; a restart file gets whole books
  if (step == update->laststep || (output->restart_flag && step == output->next_restart))
    collect_ghosts();
  if (!capture) return;
  double **v = atom->v;
  for (int i = 0; i < atom->nlocal; i++)
    for (int c = 0; c < 3; c++) dvkick[i][c] = v[i][c] - vtmp[i][c];
  kick_step = step;
  capture = 0;
}

void FixKelvinBreakAccounts::min_setup(int) { min_post_force(0); }

void FixKelvinBreakAccounts::min_post_force(int)
{
  // no dynamics: dashpot power of minimizer iterations is not energy dissipated
  ghosts_dirty = 1;
  collect_ghosts();
  for (int i = 0; i < atom->nlocal; i++) {
    heat[i] -= heat_last[i];
    heat_last[i] = 0.0;
  }
  pending_weight = 0.0;
  kick_step = -1;
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakAccounts::write_restart(FILE *fp)
{
  // called on every rank: the books of atoms gone are summed, proc 0 writes
  double gone[NPUBLIC];
  MPI_Allreduce(retired, gone, NPUBLIC, MPI_DOUBLE, MPI_SUM, world);
  // the crossing breaks of this step, from every rank (collective, as this function)
  share_kicks();
  if (comm->me != 0) return;
  // format 3 (a tag first; format 1, without it, starts with kick_step >= -1): the
  // simulation time and step too, which LAMMPS 2021 does not keep in restart files,
  // then the number of values of the crossing breaks and the values
  const double now = update->atime + (update->ntimestep - update->atimestep) * update->dt;
  std::vector<double> list = {RESTART_FORMAT3, (double) kick_step, pending_weight, gone[0],
                              gone[1], gone[2], now, (double) update->ntimestep,
                              (double) kicks.size()};
  list.insert(list.end(), kicks.begin(), kicks.end());
  int size = (int) (list.size() * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list.data(), sizeof(double), list.size(), fp);
}

void FixKelvinBreakAccounts::restart(char *buf)
{
  auto list = (double *) buf;
  const int v3 = list[0] == RESTART_FORMAT3;
  const int v2 = v3 || list[0] == RESTART_FORMAT2;
  if (v2) list++;
  kick_step = (bigint) list[0];
  pending_weight = list[1];
  // the books of atoms gone: proc 0 holds them from now on
  for (int c = 0; c < NPUBLIC; c++) retired[c] = (comm->me == 0) ? list[2 + c] : 0.0;
  if (!v2) return;
  // LAMMPS before 2022 restarts the clock at 0 (thermo time, event times): set it to the
  // time the file was written at, if this is that step and LAMMPS has not done so itself
  const double saved = list[2 + NPUBLIC];
  const auto step = (bigint) list[3 + NPUBLIC];
  kicks.clear();
  kicks_step = -1;
  if (v3) {
    const auto n = (std::size_t) list[4 + NPUBLIC];
    kicks.assign(list + 5 + NPUBLIC, list + 5 + NPUBLIC + n);
    kicks_step = step;
    kicks_global = 1;    // every rank reads the same global data
  }
  const double now = update->atime + (update->ntimestep - update->atimestep) * update->dt;
  if (update->ntimestep == step && std::fabs(now - saved) > 1e-12 * std::fabs(saved)) {
    update->atime = saved;
    update->atimestep = step;
    if (comm->me == 0)
      utils::logmesg(lmp, "fix KELVIN/BREAK/ACCOUNTS: simulation time {} at step {} restored "
                          "from the restart file\n", saved, step);
  }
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
  for (int i = first; i < first + n; i++) {
    buf[m++] = heat[i];
    buf[m++] = heat_last[i];
    buf[m++] = broken[i][0];
    buf[m++] = broken[i][1];
  }
  return m;
}

void FixKelvinBreakAccounts::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int i = 0; i < n; i++) {
    const int j = list[i];
    heat[j] += buf[m++];
    heat_last[j] += buf[m++];
    broken[j][0] += buf[m++];
    broken[j][1] += buf[m++];
  }
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakAccounts::totals(double *out)
{
  collect_ghosts();
  double local[NPUBLIC] = {retired[0], retired[1], retired[2]};
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++)
    for (int j = 0; j < NPUBLIC; j++) local[j] += value(i, j);
  MPI_Allreduce(local, out, NPUBLIC, MPI_DOUBLE, MPI_SUM, world);
  out[BROKEN_COUNT] *= 0.5;    // each broken bond was counted at both atoms
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakAccounts::grow_arrays(int nmax)
{
  memory->grow(heat, nmax, "kelvin/break/accounts:heat");
  memory->grow(heat_last, nmax, "kelvin/break/accounts:heat_last");
  memory->grow(broken, nmax, 2, "kelvin/break/accounts:broken");
  memory->grow(dvkick, nmax, 3, "kelvin/break/accounts:dvkick");
}

void FixKelvinBreakAccounts::copy_arrays(int i, int j, int)
{
  heat[j] = heat[i];
  heat_last[j] = heat_last[i];
  broken[j][0] = broken[i][0];
  broken[j][1] = broken[i][1];
  for (int c = 0; c < 3; c++) dvkick[j][c] = dvkick[i][c];
}

void FixKelvinBreakAccounts::set_arrays(int i)
{
  heat[i] = heat_last[i] = 0.0;
  broken[i][0] = broken[i][1] = 0.0;
  for (int c = 0; c < 3; c++) dvkick[i][c] = 0.0;
}

int FixKelvinBreakAccounts::pack_exchange(int i, double *buf)
{
  buf[0] = heat[i];
  buf[1] = heat_last[i];
  buf[2] = broken[i][0];
  buf[3] = broken[i][1];
  for (int c = 0; c < 3; c++) buf[4 + c] = dvkick[i][c];
  return NPACK;
}

int FixKelvinBreakAccounts::unpack_exchange(int nlocal, double *buf)
{
  heat[nlocal] = buf[0];
  heat_last[nlocal] = buf[1];
  broken[nlocal][0] = buf[2];
  broken[nlocal][1] = buf[3];
  for (int c = 0; c < 3; c++) dvkick[nlocal][c] = buf[4 + c];
  return NPACK;
}

int FixKelvinBreakAccounts::pack_restart(int i, double *buf)
{
  // first value: number of values of this fix for this atom, itself included
  buf[0] = NPACK + 1;
  buf[1] = heat[i];
  buf[2] = heat_last[i];
  buf[3] = broken[i][0];
  buf[4] = broken[i][1];
  const int valid = (kick_step == update->ntimestep);
  for (int c = 0; c < 3; c++) buf[5 + c] = valid ? dvkick[i][c] : 0.0;
  return NPACK + 1;
}

void FixKelvinBreakAccounts::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  heat[nlocal] = extra[nlocal][m++];
  heat_last[nlocal] = extra[nlocal][m++];
  broken[nlocal][0] = extra[nlocal][m++];
  broken[nlocal][1] = extra[nlocal][m++];
  for (int c = 0; c < 3; c++) dvkick[nlocal][c] = extra[nlocal][m++];
}

int FixKelvinBreakAccounts::size_restart(int) { return NPACK + 1; }
int FixKelvinBreakAccounts::maxsize_restart() { return NPACK + 1; }

double FixKelvinBreakAccounts::memory_usage()
{
  return (double) atom->nmax * (NPACK) * sizeof(double) + (double) nmax_tmp * 6 * sizeof(double);
}
