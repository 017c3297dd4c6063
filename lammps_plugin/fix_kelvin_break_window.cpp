/* ----------------------------------------------------------------------
   viscocrack - fix kelvin/break/window (see the header)

   fix ID group kelvin/break/window v_tip ahead A [shift S] [hold H] [every N]

   v_tip   = equal-style variable: the crack tip along the strip (y)
   ahead A = keep at least A (distance) of strip ahead of the tip
   shift S = rows moved at a time (default 10)
   hold H  = rows at the front held at the affine state (default 2)
   every N = check the tip every N steps (default 10)

   Global vector: 1 energy brought in with the added rows, 2 mechanical
   energy taken out with the dropped rows (kinetic + bonds cut), 3 rows
   moved, 4 y of the back row, 5 y of the front row, 6 the kinetic part of 2.
------------------------------------------------------------------------- */

#include "fix_kelvin_break_window.h"
#include "viscocrack_compat.h"

#include "bond_kelvin_break.h"
#include "fix_heun.h"
#include "fix_nve_2d.h"
#include "fix_kelvin_break_accounts.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "input.h"
#include "modify.h"
#include "update.h"
#include "variable.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

static constexpr int NKEYS = 15;    // (di, dj) in [-2, 2] x [-1, 1]
static inline int key_of(int di, int dj) { return (dj + 1) * 5 + (di + 2); }

/* ---------------------------------------------------------------------- */

FixKelvinBreakWindow::FixKelvinBreakWindow(LAMMPS *_lmp, int narg, char **arg) :
    Fix(_lmp, narg, arg), ivar(-1), ahead(0.0), shift(10), hold(2), pending(-1), shift_rows(0),
    have_template(0), W(0), nrows(0), a(1.0), jlo(0), rows_moved(0), e_in(0.0), e_out(0.0),
    ke_out(0.0), books(nullptr)
{
  if (narg < 6 || strncmp(arg[3], "v_", 2) != 0)
    error->all(FLERR, "Fix kelvin/break/window needs: fix ID group kelvin/break/window v_tip "
                      "ahead A [shift S] [hold H] [every N]");
  tipvar = arg[3] + 2;
  nevery = 10;
  int got_ahead = 0;
  int iarg = 4;
  while (iarg < narg) {
    if (iarg + 1 >= narg)
      error->all(FLERR, "Fix kelvin/break/window: keyword {} needs a value", arg[iarg]);
    const char *key = arg[iarg], *val = arg[iarg + 1];
    if (strcmp(key, "ahead") == 0) {
      ahead = utils::numeric(FLERR, val, false, lmp);
      if (!(ahead > 0.0) || !std::isfinite(ahead))
        error->all(FLERR, "Fix kelvin/break/window: ahead = {} is out of range; need A > 0", val);
      got_ahead = 1;
    } else if (strcmp(key, "shift") == 0) {
      shift = utils::inumeric(FLERR, val, false, lmp);
      if (shift < 1)
        error->all(FLERR, "Fix kelvin/break/window: shift = {} is out of range; need S >= 1", val);
    } else if (strcmp(key, "hold") == 0) {
      hold = utils::inumeric(FLERR, val, false, lmp);
      if (hold < 0)
        error->all(FLERR, "Fix kelvin/break/window: hold = {} is out of range; need H >= 0", val);
    } else if (strcmp(key, "every") == 0) {
      nevery = utils::inumeric(FLERR, val, false, lmp);
      if (nevery < 1)
        error->all(FLERR, "Fix kelvin/break/window: every = {} is out of range; need N >= 1", val);
    } else {
      error->all(FLERR, "Fix kelvin/break/window: unknown keyword {}; allowed: ahead, shift, "
                        "hold, every", key);
    }
    iarg += 2;
  }
  if (!got_ahead) error->all(FLERR, "Fix kelvin/break/window: keyword ahead is required");
  if (igroup != 0) error->all(FLERR, "Fix kelvin/break/window: group must be all");

  vector_flag = 1;
  size_vector = 6;
  global_freq = 1;
  extvector = -1;
  extlist = new int[size_vector]{1, 1, 0, 0, 0, 1};
  restart_global = 1;
  force_reneighbor = 1;
  next_reneighbor = -1;
}

FixKelvinBreakWindow::~FixKelvinBreakWindow()
{
  delete[] extlist;
}

int FixKelvinBreakWindow::setmask()
{
  return PRE_EXCHANGE | POST_FORCE | END_OF_STEP;
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakWindow::init()
{
  ivar = input->variable->find(tipvar.c_str());
  if (ivar < 0)
    error->all(FLERR, "Fix kelvin/break/window: variable {} does not exist", tipvar);
  if (!input->variable->equalstyle(ivar))
    error->all(FLERR, "Fix kelvin/break/window: variable {} is not equal-style", tipvar);
  if (!dynamic_cast<BondKelvinBreak *>(force->bond))
    error->all(FLERR, "Fix kelvin/break/window requires bond style kelvin/break");
  books = dynamic_cast<FixKelvinBreakAccounts *>(vccompat::get_fix_by_id(modify, BondKelvinBreak::accounts_id));
  if (!books) error->all(FLERR, "Fix kelvin/break/window: the bond style has no energy books yet");
  if (atom->map_style == Atom::MAP_NONE)
    error->all(FLERR, "Fix kelvin/break/window needs an atom map: add 'atom_modify map array'");
  if (domain->dimension != 2) error->all(FLERR, "Fix kelvin/break/window is for 2d strips");
  if (domain->yperiodic)
    error->all(FLERR, "Fix kelvin/break/window: the strip must not be periodic along y");
  for (auto f : vccompat::get_fix_list(modify))
    if (dynamic_cast<FixViscocrackHeun *>(f))
      error->all(FLERR, "Fix kelvin/break/window works with velocity-Verlet integrators (fix "
                        "nve, nve/2d), not fix heun");
  // a conveyor moves the dropped rows from the back to the front: LAMMPS migrates atoms
  // to neighbouring ranks only, so at most two ranks may split the strip along y
  if (comm->procgrid[1] > 2)
    error->all(FLERR, "Fix kelvin/break/window: {} ranks split the strip along y; at most 2 "
                      "may (use 'processors * 1 1' or 'processors * 2 1')", comm->procgrid[1]);
  for (int k = 1; k < 4; k++)
    if (force->special_lj[k] != 1.0 || force->special_coul[k] != 1.0)
      error->all(FLERR, "Fix kelvin/break/window keeps no special lists: use "
                        "'special_bonds lj/coul 1 1 1' (no pair style needs them)");
  if (!have_template) {
    learn_template();
    have_template = 1;
  }
  if (atom->natoms != (bigint) W * nrows)
    error->all(FLERR, "Fix kelvin/break/window: {} atoms, but the window's layout has {} x {}",
               atom->natoms, W, nrows);
  if (shift + hold + 2 > nrows / 2)
    error->all(FLERR, "Fix kelvin/break/window: shift {} and hold {} rows are too many for a "
                      "window of {} rows", shift, hold, nrows);
  if (ahead > 0.75 * nrows * a)
    error->all(FLERR, "Fix kelvin/break/window: ahead = {} is more than 3/4 of the window's "
                      "length {}", ahead, nrows * a);
}

/* ----------------------------------------------------------------------
   the strip's layout, from the data file as read (before anything moved)
------------------------------------------------------------------------- */

void FixKelvinBreakWindow::learn_template()
{
  int dim;
  const double *r0 = (const double *) force->bond->extract("r0", dim);
  a = r0[1];
  double **x = atom->x;
  const tagint *tag = atom->tag;
  const int *type = atom->type, *mask = atom->mask;
  const int nlocal = atom->nlocal;

  double ymin_me = 1e300, ymin;
  for (int i = 0; i < nlocal; i++) ymin_me = std::min(ymin_me, x[i][1]);
  MPI_Allreduce(&ymin_me, &ymin, 1, MPI_DOUBLE, MPI_MIN, world);
  // the bottom row: y within a/2 of the lowest atom (odd columns sit a/2 higher)
  bigint nb_me = 0, nb;
  for (int i = 0; i < nlocal; i++)
    if (x[i][1] < ymin + 0.75 * a) nb_me++;
  MPI_Allreduce(&nb_me, &nb, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  W = (int) nb;
  if (W < 4 || atom->natoms % W != 0)
    error->all(FLERR, "Fix kelvin/break/window: the strip's bottom row has {} atoms and the "
                      "strip {}; need a triangular strip of whole rows (atom IDs 1 + i + W j, "
                      "as viscocrack's lattice writes)", W, atom->natoms);
  nrows = (int) (atom->natoms / W);
  if (nrows < 8) error->all(FLERR, "Fix kelvin/break/window: a window of {} rows is too short", nrows);
  jlo = 0;

  std::vector<double> cx(W, 0.0), cy(W, 0.0), cnt(W, 0.0);
  for (int i = 0; i < nlocal; i++)
    if (tag[i] <= W) {
      cx[tag[i] - 1] = x[i][0];
      cy[tag[i] - 1] = x[i][1];
      cnt[tag[i] - 1] = 1.0;
    }
  col_x.assign(W, 0.0);
  col_y0.assign(W, 0.0);
  std::vector<double> call(W);
  MPI_Allreduce(cx.data(), col_x.data(), W, MPI_DOUBLE, MPI_SUM, world);
  MPI_Allreduce(cy.data(), col_y0.data(), W, MPI_DOUBLE, MPI_SUM, world);
  MPI_Allreduce(cnt.data(), call.data(), W, MPI_DOUBLE, MPI_SUM, world);
  for (int c = 0; c < W; c++)
    if (call[c] != 1.0)
      error->all(FLERR, "Fix kelvin/break/window: atom ID {} of the bottom row is missing", c + 1);
  check_layout();

  // atom types per column (bottom row, interior rows, top row) and the groups of each type
  const int ntypes = atom->ntypes;
  std::vector<int> tmin(3 * W, INT_MAX), tmax(3 * W, INT_MIN), t_lo(3 * W), t_hi(3 * W);
  std::vector<int> mor(ntypes + 1, 0), mand(ntypes + 1, ~0), m_or(ntypes + 1), m_and(ntypes + 1);
  for (int i = 0; i < nlocal; i++) {
    const int c = column(tag[i]);
    const bigint j = row(tag[i]);
    const int k = (j == 0) ? 0 : (j == nrows - 1 ? 2 : 1);
    tmin[k * W + c] = std::min(tmin[k * W + c], type[i]);
    tmax[k * W + c] = std::max(tmax[k * W + c], type[i]);
    mor[type[i]] |= mask[i];
    mand[type[i]] &= mask[i];
  }
  MPI_Allreduce(tmin.data(), t_lo.data(), 3 * W, MPI_INT, MPI_MIN, world);
  MPI_Allreduce(tmax.data(), t_hi.data(), 3 * W, MPI_INT, MPI_MAX, world);
  MPI_Allreduce(mor.data(), m_or.data(), ntypes + 1, MPI_INT, MPI_BOR, world);
  MPI_Allreduce(mand.data(), m_and.data(), ntypes + 1, MPI_INT, MPI_BAND, world);
  type_bottom.assign(W, 0);
  type_mid.assign(W, 0);
  type_top.assign(W, 0);
  for (int k = 0; k < 3; k++)
    for (int c = 0; c < W; c++) {
      if (t_lo[k * W + c] != t_hi[k * W + c])
        error->all(FLERR, "Fix kelvin/break/window: column {} has atoms of types {} and {} in "
                          "its {} rows; the window repeats a strip whose types depend on the "
                          "column only", c, t_lo[k * W + c], t_hi[k * W + c],
                   k == 1 ? "interior" : (k == 0 ? "bottom" : "top"));
      (k == 0 ? type_bottom : (k == 1 ? type_mid : type_top))[c] = t_lo[k * W + c];
    }
  mask_of_type.assign(ntypes + 1, 0);
  for (int t = 1; t <= ntypes; t++) {
    if (m_or[t] != m_and[t] && m_or[t] != 0)
      error->all(FLERR, "Fix kelvin/break/window: atoms of type {} are in different groups; "
                        "define the strip's groups by atom type so that new rows join them", t);
    mask_of_type[t] = m_or[t];
  }

  // the bonds a site owns (to its neighbours of higher row, or of the same row and a
  // higher column), with their types, from the interior rows
  std::vector<int> bt(W * NKEYS, 0), bmin(W * NKEYS, INT_MAX), b_hi(W * NKEYS), b_lo(W * NKEYS);
  const int *num_bond = atom->num_bond;
  int **bond_type = atom->bond_type;
  tagint **bond_atom = atom->bond_atom;
  for (int i = 0; i < nlocal; i++) {
    const int c = column(tag[i]);
    const bigint j = row(tag[i]);
    if (j == 0 || j == nrows - 1) continue;
    for (int m = 0; m < num_bond[i]; m++) {
      if (bond_type[i][m] <= 0) continue;
      const int pc = column(bond_atom[i][m]);
      const int di = pc - c, dj = (int) (row(bond_atom[i][m]) - j);
      if (!(dj > 0 || (dj == 0 && di > 0))) continue;
      if (di < -2 || di > 2 || dj < -1 || dj > 1)
        error->all(FLERR, "Fix kelvin/break/window: atom {} has a bond to atom {}, which is not "
                          "a lattice neighbour", tag[i], bond_atom[i][m]);
      const int k = c * NKEYS + key_of(di, dj);
      bt[k] = std::max(bt[k], bond_type[i][m]);
      bmin[k] = std::min(bmin[k], bond_type[i][m]);
    }
  }
  MPI_Allreduce(bt.data(), b_hi.data(), W * NKEYS, MPI_INT, MPI_MAX, world);
  MPI_Allreduce(bmin.data(), b_lo.data(), W * NKEYS, MPI_INT, MPI_MIN, world);
  bonds_up.assign(W * MAXB * 3, 0);
  nbonds_up.assign(W, 0);
  for (int c = 0; c < W; c++)
    for (int dj = -1; dj <= 1; dj++)
      for (int di = -2; di <= 2; di++) {
        const int k = c * NKEYS + key_of(di, dj);
        if (b_hi[k] <= 0) continue;
        if (b_lo[k] != b_hi[k])
          error->all(FLERR, "Fix kelvin/break/window: the bonds of column {} to ({:+d}, {:+d}) have "
                            "types {} and {}; the window repeats a strip whose bond types depend "
                            "on the column only", c, di, dj, b_lo[k], b_hi[k]);
        int &n = nbonds_up[c];
        if (n >= MAXB) error->all(FLERR, "Fix kelvin/break/window: too many bonds per site");
        bonds_up[(c * MAXB + n) * 3 + 0] = di;
        bonds_up[(c * MAXB + n) * 3 + 1] = dj;
        bonds_up[(c * MAXB + n) * 3 + 2] = b_hi[k];
        n++;
      }
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakWindow::check_layout()
{
  double **x = atom->x;
  const tagint *tag = atom->tag;
  int bad = 0;
  tagint which = 0;
  for (int i = 0; i < atom->nlocal && !bad; i++) {
    const int c = column(tag[i]);
    const bigint j = row(tag[i]);
    if (fabs(x[i][0] - col_x[c]) > 1e-6 * a || fabs(x[i][1] - site_y(c, j)) > 1e-6 * a) {
      bad = 1;
      which = tag[i];
    }
  }
  int any;
  MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, world);
  if (any)
    error->all(FLERR, "Fix kelvin/break/window: the atoms are not laid out as a strip with "
                      "atom IDs 1 + i + W j (column i, row j, W = {}){}; build the data file "
                      "with viscocrack (viscocrack lattice) and define the window before the "
                      "first run", W, bad ? fmt::format(", e.g. atom {}", which) : "");
}

double FixKelvinBreakWindow::front_y() const
{
  double y = 1e300;
  for (int c = 0; c < W; c++) y = std::min(y, site_y(c, jlo + nrows - 1));
  return y;
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakWindow::setup(int vflag)
{
  post_force(vflag);
}

void FixKelvinBreakWindow::end_of_step()
{
  if (update->ntimestep % nevery) return;
  const double tip = input->variable->compute_equal(ivar);
  const double need = tip + ahead - front_y();
  if (!(need > 0.0) || pending >= 0) return;
  const int n = std::max(shift, (int) ceil(need / a));
  if (n > nrows / 2)
    error->all(FLERR, "Fix kelvin/break/window: the tip at {} is {} rows past where the window "
                      "keeps it; check more often (every) or give it more room (ahead)", tip, n);
  shift_rows = n;
  pending = update->ntimestep + 1;
  next_reneighbor = pending;
}

void FixKelvinBreakWindow::pre_exchange()
{
  if (pending != update->ntimestep) return;
  do_shift(shift_rows);
  pending = -1;
}

/* ----------------------------------------------------------------------
   the front rows stay at the affine state of the strip far ahead: no force,
   no velocity (held atoms are at their lattice sites, so the test is on y)
------------------------------------------------------------------------- */

void FixKelvinBreakWindow::post_force(int)
{
  if (hold <= 0) return;
  const double ycut = front_y() - (hold - 0.5) * a;
  double **x = atom->x, **f = atom->f, **v = atom->v;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++)
    if (x[i][1] > ycut) {
      f[i][0] = f[i][1] = f[i][2] = 0.0;
      v[i][0] = v[i][1] = v[i][2] = 0.0;
    }
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakWindow::add_bond(int i, int type, tagint partner)
{
  int &n = atom->num_bond[i];
  if (n >= atom->bond_per_atom)
    error->one(FLERR, "Fix kelvin/break/window: atom {} would have more than {} bonds",
               atom->tag[i], atom->bond_per_atom);
  atom->bond_type[i][n] = type;
  atom->bond_atom[i][n] = partner;
  n++;
}

/* ----------------------------------------------------------------------
   move the nshift back rows to the front, as intact pre-strained lattice.
   Called in pre_exchange: x = x(n+1), v = v(n+1/2), f = f(n); atoms have not
   migrated yet, so the ghosts of the last build are the right ones.
------------------------------------------------------------------------- */

void FixKelvinBreakWindow::do_shift(int nshift)
{
  books->collect_ghosts();
  comm->forward_comm();    // ghost positions at x(n+1): the bonds that are cut need them

  int dim;
  const double *kk = (const double *) force->bond->extract("k", dim);
  const double *rr0 = (const double *) force->bond->extract("r0", dim);
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const double *rmass = atom->rmass, *mass = atom->mass;
  tagint *tag = atom->tag;
  int *type = atom->type, *mask = atom->mask;
  int *num_bond = atom->num_bond;
  int **bond_type = atom->bond_type;
  tagint **bond_atom = atom->bond_atom;
  const int nlocal = atom->nlocal;
  const int newton_bond = force->newton_bond;
  const double hdt = 0.5 * update->dt * force->ftm2v;
  const bigint jcut = jlo + nshift, jhi = jlo + nrows - 1, jtop = jhi + nshift;

  auto lower = [&](tagint p, tagint q) {    // is p the lower end of a bond p-q?
    const bigint jp = row(p), jq = row(q);
    return jp < jq || (jp == jq && column(p) < column(q));
  };
  auto spring = [&](int btype, double dx, double dy) {
    const double dr = sqrt(dx * dx + dy * dy) - rr0[btype];
    return 0.5 * kk[btype] * dr * dr;
  };

  // ---- what leaves: kinetic energy of the dropped atoms (at v(n+1) ~ v(n+1/2) + dt/2 f/m)
  // and the springs of every intact bond with a dropped end, counted at its lower end
  double out_me[2] = {0.0, 0.0}, in_me = 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (row(tag[i]) >= jcut) continue;
    const double m = rmass ? rmass[i] : mass[type[i]];
    double ke = 0.0;
    for (int c = 0; c < 2; c++) {
      const double u = v[i][c] + hdt * f[i][c] / m;
      ke += u * u;
    }
    out_me[0] += 0.5 * m * ke;
    for (int b = 0; b < num_bond[i]; b++) {
      if (bond_type[i][b] <= 0 || !lower(tag[i], bond_atom[i][b])) continue;
      const int p = atom->map(bond_atom[i][b]);
      if (p < 0)
        error->one(FLERR, "Fix kelvin/break/window: bond partner {} of atom {} is missing",
                   bond_atom[i][b], tag[i]);
      out_me[1] += spring(bond_type[i][b], x[i][0] - x[p][0], x[i][1] - x[p][1]);
    }
    books->retire(i);
  }

  // ---- the rewiring (a moved atom is at rest in fix nve/2d's prediction too)
  FixViscocrackNVE2D *const predictor = books->predictor();
  for (int i = 0; i < nlocal; i++) {
    const int c = column(tag[i]);
    const bigint j = row(tag[i]);
    if (j < jcut) {
      // a dropped atom comes back at the front, at rest at its lattice site
      const bigint jn = j + nrows;
      x[i][0] = col_x[c];
      x[i][1] = site_y(c, jn);
      v[i][0] = v[i][1] = v[i][2] = 0.0;
      if (predictor) predictor->rest(i);
      type[i] = (jn == jtop) ? type_top[c] : type_mid[c];
      mask[i] = mask_of_type[type[i]];
      num_bond[i] = 0;
      for (int b = 0; b < nbonds_up[c]; b++) {    // bonds it owns: to higher sites
        const int *t = &bonds_up[(c * MAXB + b) * 3];
        const int pc = c + t[0];
        const bigint pj = jn + t[1];
        if (pc < 0 || pc >= W || pj > jtop) continue;
        add_bond(i, t[2], tag_of(pc, pj));
        in_me += spring(t[2], col_x[c] - col_x[pc], site_y(c, jn) - site_y(pc, pj));
      }
      if (!newton_bond) {    // and the copies of the bonds its lower neighbours own
        for (int oc = std::max(0, c - 2); oc <= std::min(W - 1, c + 2); oc++)
          for (int b = 0; b < nbonds_up[oc]; b++) {
            const int *t = &bonds_up[(oc * MAXB + b) * 3];
            if (oc + t[0] != c) continue;
            const bigint oj = jn - t[1];
            if (oj < jcut) continue;
            add_bond(i, t[2], tag_of(oc, oj));
          }
      }
      continue;
    }
    // a surviving atom: no bond to the dropped rows any more ...
    int keep = 0;
    for (int b = 0; b < num_bond[i]; b++)
      if (row(bond_atom[i][b]) >= jcut) {
        bond_type[i][keep] = bond_type[i][b];
        bond_atom[i][keep] = bond_atom[i][b];
        keep++;
      }
    num_bond[i] = keep;
    // ... and the rows of the old front bond to the new rows above them
    for (int b = 0; b < nbonds_up[c]; b++) {
      const int *t = &bonds_up[(c * MAXB + b) * 3];
      const int pc = c + t[0];
      const bigint pj = j + t[1];
      if (pc < 0 || pc >= W || pj <= jhi || pj > jtop) continue;
      add_bond(i, t[2], tag_of(pc, pj));
      in_me += spring(t[2], x[i][0] - col_x[pc], x[i][1] - site_y(pc, pj));
    }
    if (j == jhi && type[i] != type_mid[c]) {
      type[i] = type_mid[c];
      mask[i] = mask_of_type[type[i]];
    }
    if (j == jcut && type[i] != type_bottom[c]) {
      type[i] = type_bottom[c];
      mask[i] = mask_of_type[type[i]];
    }
  }

  double out_all[2], in_all;
  MPI_Allreduce(out_me, out_all, 2, MPI_DOUBLE, MPI_SUM, world);
  MPI_Allreduce(&in_me, &in_all, 1, MPI_DOUBLE, MPI_SUM, world);
  ke_out += out_all[0];
  e_out += out_all[0] + out_all[1];
  e_in += in_all;
  jlo = jcut;
  rows_moved += nshift;

  bigint nb_me = 0;
  for (int i = 0; i < nlocal; i++) nb_me += num_bond[i];
  MPI_Allreduce(&nb_me, &atom->nbonds, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (!newton_bond) atom->nbonds /= 2;
}

/* ---------------------------------------------------------------------- */

double FixKelvinBreakWindow::compute_vector(int n)
{
  switch (n) {
    case 0: return e_in;
    case 1: return e_out;
    case 2: return (double) rows_moved;
    case 3: {
      double y = 1e300;
      for (int c = 0; c < W; c++) y = std::min(y, site_y(c, jlo));
      return y;
    }
    case 4: return front_y();
    case 5: return ke_out;
    default: return 0.0;
  }
}

/* ---------------------------------------------------------------------- */

void FixKelvinBreakWindow::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  std::vector<double> list = {(double) have_template, (double) W, (double) nrows, a,
                              (double) jlo, (double) rows_moved, e_in, e_out, ke_out,
                              (double) mask_of_type.size()};
  for (int c = 0; c < W; c++) {
    list.insert(list.end(), {col_x[c], col_y0[c], (double) type_bottom[c], (double) type_mid[c],
                             (double) type_top[c], (double) nbonds_up[c]});
    for (int k = 0; k < MAXB * 3; k++) list.push_back(bonds_up[c * MAXB * 3 + k]);
  }
  for (int m : mask_of_type) list.push_back((double) m);
  const int size = (int) (list.size() * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list.data(), sizeof(double), list.size(), fp);
}

void FixKelvinBreakWindow::restart(char *buf)
{
  auto d = (double *) buf;
  int k = 0;
  have_template = (int) d[k++];
  W = (int) d[k++];
  nrows = (int) d[k++];
  a = d[k++];
  jlo = (bigint) d[k++];
  rows_moved = (bigint) d[k++];
  e_in = d[k++];
  e_out = d[k++];
  ke_out = d[k++];
  const int nmask = (int) d[k++];
  col_x.assign(W, 0.0);
  col_y0.assign(W, 0.0);
  type_bottom.assign(W, 0);
  type_mid.assign(W, 0);
  type_top.assign(W, 0);
  nbonds_up.assign(W, 0);
  bonds_up.assign(W * MAXB * 3, 0);
  for (int c = 0; c < W; c++) {
    col_x[c] = d[k++];
    col_y0[c] = d[k++];
    type_bottom[c] = (int) d[k++];
    type_mid[c] = (int) d[k++];
    type_top[c] = (int) d[k++];
    nbonds_up[c] = (int) d[k++];
    for (int q = 0; q < MAXB * 3; q++) bonds_up[c * MAXB * 3 + q] = (int) d[k++];
  }
  mask_of_type.assign(nmask, 0);
  for (int t = 0; t < nmask; t++) mask_of_type[t] = (int) d[k++];
}
