/* ----------------------------------------------------------------------
   viscocrack - bond style kelvin/break

   F_i = -[K (r - r0) + eta0 n.(v_i - v_j)] n,  n = (x_i - x_j)/r,  F_j = -F_i
   The bond breaks, for good, in the first force evaluation in which
   |r - r0| > u_th (or r - r0 > u_th with "break tension").  With "substep
   yes" (velocity Verlet) that evaluation still applies the bond's force,
   weighted so that the bond's impulse ends at the crossing inside the step.
------------------------------------------------------------------------- */

#include "bond_kelvin_break.h"
#include "viscocrack_compat.h"

#include "fix_kelvin_break_accounts.h"
#include "kelvin_break_listener.h"
#include "kelvin_scheme.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>

// the packed kernel's run-time choice needs the compiler's target attribute and CPU probe
#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define VISCOCRACK_X86_DISPATCH 1
#else
#define VISCOCRACK_X86_DISPATCH 0
#endif

using namespace LAMMPS_NS;

const char *const BondKelvinBreak::accounts_id = "KELVIN_BREAK_ACCOUNTS";

/* ---------------------------------------------------------------------- */

BondKelvinBreak::BondKelvinBreak(LAMMPS *_lmp) :
    Bond(_lmp), break_mode(BREAK_BOTH), virial_elastic(0), substep(0), simd(1),
    block(new KelvinBlock::Block), coef_uniform(0), terms_fn(nullptr), terms_name(nullptr),
    damp_virial_request(0),
    vdamp(nullptr), nmax_vdamp(0), vdamp_valid(0), watch(0), k(nullptr), r0(nullptr), eta0(nullptr),
    uth(nullptr), accounts(nullptr)
{
  // broken bonds get type 0; the partial topology builder then skips them,
  // so atoms of a broken bond may fly apart without "Bond atoms missing"
  // (LAMMPS before 4 May 2022: the books switch the builder, viscocrack_compat.h)
#if VISCOCRACK_HAVE_BOND_PARTIAL
  partial_flag = 1;
#endif
  reinitflag = 0;
#if VISCOCRACK_HAVE_BOND_SVECTOR
  single_extra = 2;
  svector = new double[single_extra];
#endif
}

/* ---------------------------------------------------------------------- */

BondKelvinBreak::~BondKelvinBreak()
{
  if (copymode) return;
#if VISCOCRACK_HAVE_BOND_SVECTOR
  delete[] svector;
#endif
  memory->destroy(vdamp);
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(k);
    memory->destroy(r0);
    memory->destroy(eta0);
    memory->destroy(uth);
  }
}

/* ---------------------------------------------------------------------- */

void BondKelvinBreak::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  accounts->begin_evaluation();

  const int want_vdamp = damp_virial_request && vflag_atom;
  vdamp_valid = want_vdamp;
  if (want_vdamp) {
    if (atom->nmax > nmax_vdamp) {
      memory->destroy(vdamp);
      nmax_vdamp = atom->nmax;
      memory->create(vdamp, nmax_vdamp, 6, "kelvin/break:vdamp");
    }
    const int nall = atom->nlocal + atom->nghost;
    for (int i = 0; i < nall; i++)
      for (int j = 0; j < 6; j++) vdamp[i][j] = 0.0;
  }

  // 2^4 instances; only the fast path (no energy/virial, no damping virial) runs on
  // most steps
  const int nb = force->newton_bond, d2 = domain->dimension == 2;
  const int sel = (evflag ? 8 : 0) | (nb ? 4 : 0) | (want_vdamp ? 2 : 0) | (d2 ? 1 : 0);
  switch (sel) {
    case 0: eval<0, 0, 0, 0>(); break;
    case 1: eval<0, 0, 0, 1>(); break;
    case 2: eval<0, 0, 1, 0>(); break;
    case 3: eval<0, 0, 1, 1>(); break;
    case 4: eval<0, 1, 0, 0>(); break;
    case 5: eval<0, 1, 0, 1>(); break;
    case 6: eval<0, 1, 1, 0>(); break;
    case 7: eval<0, 1, 1, 1>(); break;
    case 8: eval<1, 0, 0, 0>(); break;
    case 9: eval<1, 0, 0, 1>(); break;
    case 10: eval<1, 0, 1, 0>(); break;
    case 11: eval<1, 0, 1, 1>(); break;
    case 12: eval<1, 1, 0, 0>(); break;
    case 13: eval<1, 1, 0, 1>(); break;
    case 14: eval<1, 1, 1, 0>(); break;
    default: eval<1, 1, 1, 1>(); break;
  }
  accounts->end_evaluation();
  if (watch) watch_stretch();
}

/* ----------------------------------------------------------------------
   the largest stretch of the intact bonds of each type (a forced crack's
   consistency: no other bond may reach the stretch of the bond being cut);
   a pass of its own, so that runs without the watch pay nothing for it
------------------------------------------------------------------------- */

void BondKelvinBreak::watch_stretch()
{
  const int ntypes = atom->nbondtypes;
  if ((int) stretch_max.size() != ntypes + 1) {
    stretch_max.assign(ntypes + 1, StretchMax{-1.0, 0.0, 0.0, -1e300, 0.0, 0.0, -1, -1});
  }
  double **x = atom->x;
  int **bondlist = neighbor->bondlist;
  const int nbondlist = neighbor->nbondlist;
  const bigint step = update->ntimestep;
  // a bond listed on two ranks (newton_bond off) is seen twice: harmless for a maximum
  for (int n = 0; n < nbondlist; n++) {
    const int type = bondlist[n][2];
    if (type <= 0) continue;
    const int i1 = bondlist[n][0], i2 = bondlist[n][1];
    const double dx = x[i1][0] - x[i2][0], dy = x[i1][1] - x[i2][1], dz = x[i1][2] - x[i2][2];
    const double dr = sqrt(dx * dx + dy * dy + dz * dz) - r0[type];
    StretchMax &m = stretch_max[type];
    if (fabs(dr) > m.absval) {
      m.absval = fabs(dr);
      m.absx = 0.5 * (x[i1][0] + x[i2][0]);
      m.absy = 0.5 * (x[i1][1] + x[i2][1]);
      m.abs_step = step;
    }
    if (dr > m.ten) {
      m.ten = dr;
      m.tenx = 0.5 * (x[i1][0] + x[i2][0]);
      m.teny = 0.5 * (x[i1][1] + x[i2][1]);
      m.ten_step = step;
    }
  }
}

void BondKelvinBreak::take_stretch(std::vector<StretchMax> &out)
{
  const int ntypes = atom->nbondtypes;
  if ((int) stretch_max.size() != ntypes + 1)
    stretch_max.assign(ntypes + 1, StretchMax{-1.0, 0.0, 0.0, -1e300, 0.0, 0.0, -1, -1});
  out = stretch_max;
  for (auto &m : stretch_max) m = StretchMax{-1.0, 0.0, 0.0, -1e300, 0.0, 0.0, -1, -1};
}

/* ---------------------------------------------------------------------- */

namespace {
// LAMMPS's per-atom and bond-list arrays are contiguous blocks behind their row
// pointers; indexing the block saves one dependent load per access
struct dbl3_t { double x, y, z; };
struct int3_t { int a, b, t; };
struct pred_t { double ux, uy, ddx, ddy; };    // fix nve/2d's prediction of an atom
}    // namespace

namespace LAMMPS_NS {
namespace KelvinBlock {

  // the arithmetic of one block of bonds, in place: every lane the same operations in
  // the same order, so the AVX2 and the generic build give the same bits (no FMA: it
  // would round differently)
  // PRED (fix nve/2d predict yes): the dashpots see u = v(n-1/2) + dd, dd = dt/2 a(n-1),
  // and the work they do in the step's two half kicks is dt F.v(n) exactly, v(n) = u +
  // dt/2 (a(n) - a(n-1)).  Booking dt eta (n.du)^2 per bond drifts at second order
  // (twice the drift of the Verlet rule in the crack scene); booking dt eta ((n.du)^2 -
  // (n.ddd)^2) makes the books of a linear mode that decays from rest exact, as the
  // Verlet rule is (docs/energy_books.md).  The first step of a fresh run adds
  // -dt eta (n.dv(0)) (n.ddd)/2, v(0) = u - 2 dd: the setup evaluation had v(0)
  // itself, not a prediction (a lattice started with thermal velocities)
  template <int TWO_D, int PRED>
  static inline __attribute__((always_inline)) int terms_body(Block &b, int both, double nhdtw)
  {
    static_assert(!PRED || TWO_D, "fix nve/2d predicts in 2d scenes only");
    int beyond = 0;
    for (int j = 0; j < SIZE; j++) {
      const double dx = b.dx[j], dy = b.dy[j], dz = TWO_D ? 0.0 : b.dz[j];
      const double rsq = dx * dx + dy * dy + dz * dz;
      // 1/r^2 is divided out while the square root runs: the forces need r only in
      // the spring term, so the two long-latency operations overlap
      const double r = sqrt(rsq);
      const double rinv2 = 1.0 / rsq;
      const double dr = r - b.r0[j];
      // r n.(v_i - v_j)
      const double rdv = dx * b.dvx[j] + dy * b.dvy[j] + (TWO_D ? 0.0 : dz * b.dvz[j]);
      const double fel = -b.k[j] * dr * r * rinv2;    // spring force / r
      const double fdmp = -b.eta[j] * rdv * rinv2;    // dashpot force / r
      const double s = both ? fabs(dr) : dr;
      beyond |= s > b.uth[j];
      b.r[j] = r;
      b.dr[j] = dr;
      b.rdv[j] = rdv;
      b.fel[j] = fel;
      b.fdmp[j] = fdmp;
      b.fbond[j] = fel + fdmp;
      // dashpot power eta0 (n.dv)^2 = -fdmp (r n.dv), times the step's weight
      if (PRED) {
        const double rdd = dx * b.ddx[j] + dy * b.ddy[j];
        b.q[j] = nhdtw * (fdmp * rdv + b.eta[j] * (rdd + b.start * (0.5 * rdv - rdd)) * rdd * rinv2);
      } else
        b.q[j] = nhdtw * fdmp * rdv;
    }
    return beyond;
  }

#define VC_TERMS(NAME, TD, PR) \
  static int NAME(Block &b, int both, double w) { return terms_body<TD, PR>(b, both, w); }
  VC_TERMS(terms_generic_2d, 1, 0)
  VC_TERMS(terms_generic_3d, 0, 0)
  VC_TERMS(terms_generic_2d_pred, 1, 1)
#if VISCOCRACK_X86_DISPATCH
  // packed square roots and divisions: on x86 the scalar ones share one divider,
  // so four lanes of them cost about what one lane costs
#define VC_TERMS_AVX2(NAME, TD, PR) \
  __attribute__((target("avx2"))) static int NAME(Block &b, int both, double w) \
  { \
    return terms_body<TD, PR>(b, both, w); \
  }
  VC_TERMS_AVX2(terms_avx2_2d, 1, 0)
  VC_TERMS_AVX2(terms_avx2_3d, 0, 0)
  VC_TERMS_AVX2(terms_avx2_2d_pred, 1, 1)
#undef VC_TERMS_AVX2
#endif
#undef VC_TERMS

  TermsFn select(int simd, int two_d, int pred, const char **name)
  {
    if (pred && !two_d) return nullptr;    // no prediction in 3d (fix nve/2d)
#if VISCOCRACK_X86_DISPATCH
    if (simd && __builtin_cpu_supports("avx2")) {
      *name = "avx2";
      if (pred) return terms_avx2_2d_pred;
      return two_d ? terms_avx2_2d : terms_avx2_3d;
    }
#endif
    *name = "generic";
    if (pred) return terms_generic_2d_pred;
    return two_d ? terms_generic_2d : terms_generic_3d;
  }

}    // namespace KelvinBlock
}    // namespace LAMMPS_NS

/* ----------------------------------------------------------------------
   The bond list is taken in blocks of KelvinBlock::SIZE bonds: (1) gather the
   separations, relative velocities and coefficients of the block's bonds,
   (2) the arithmetic of all of them in packed lanes (terms), (3) the forces,
   heat, breaks and tallies bond by bond, in the order of the list.
------------------------------------------------------------------------- */

template <int EVFLAG, int NEWTON_BOND, int VDAMP, int TWO_D> void BondKelvinBreak::eval()
{
  using KelvinBlock::SIZE;
  const int nlocal = atom->nlocal;
  const int nbondlist = neighbor->nbondlist;
  if (nbondlist == 0) {
    cuts_pending.clear();
    return;
  }
  const auto *const x = (const dbl3_t *) atom->x[0];
  const auto *const v = (const dbl3_t *) atom->v[0];
  // predicted Verlet (fix nve/2d predict yes): the dashpots see u, a prediction of v(n+1),
  // and the books need the change dd it makes (ux uy ddx ddy per atom, one record)
  double **const pvrows = accounts->prediction();
  const auto *const pv = pvrows ? (const pred_t *) pvrows[0] : nullptr;
  const int pred = (pv != nullptr);
  auto *const f = (dbl3_t *) atom->f[0];
  const auto *const bondlist = (const int3_t *) neighbor->bondlist[0];
  // the books' heat columns, held in locals so that stores to f cannot alias them
  const auto sink = accounts->heat_sink();

  // dashpot work of this evaluation over one step, half to each atom; the books
  // (fix KELVIN/BREAK/ACCOUNTS) split it between the velocity half kicks it drives
  const double hdtw = 0.5 * update->dt * KelvinScheme::evaluation_weight(accounts->stage());
  const int mode = break_mode;
  // local copies: the compiler cannot prove the member arrays do not alias f
  const double *const kk = k, *const uu = uth;
  const double dt = update->dt;
  const int cross = crossing_now();
  KelvinBlock::Block &b = *block;
  const KelvinBlock::TermsFn terms = pred ? terms_fn_pred : terms_fn;
  b.start = (pred && accounts->first_after_fresh_setup()) ? 1.0 : 0.0;
  const Coef *const coef = lane_coef.data();
  const int uniform = coef_uniform;
  if (uniform)
    for (int j = 0; j < SIZE; j++) {
      b.k[j] = coef[1].k;
      b.r0[j] = coef[1].r0;
      b.eta[j] = coef[1].eta;
    }
  auto gather_xv = [&](int j, int i1, int i2) {
    b.dx[j] = x[i1].x - x[i2].x;
    b.dy[j] = x[i1].y - x[i2].y;
    if (pred) {    // fix nve/2d: a 2D scene, no z terms
      b.dvx[j] = pv[i1].ux - pv[i2].ux;
      b.dvy[j] = pv[i1].uy - pv[i2].uy;
      b.ddx[j] = pv[i1].ddx - pv[i2].ddx;
      b.ddy[j] = pv[i1].ddy - pv[i2].ddy;
    } else {
      b.dvx[j] = v[i1].x - v[i2].x;
      b.dvy[j] = v[i1].y - v[i2].y;
    }
    // 2D: all z are equal (LAMMPS keeps them in the plane), so the z terms vanish
    if (!TWO_D) {
      b.dz[j] = x[i1].z - x[i2].z;
      b.dvz[j] = v[i1].z - v[i2].z;
    }
  };

  // LAMMPS lists the bonds atom by atom (bondlist[n][0] is the atom that owns the
  // bond), so the first atom's force and heat are summed in registers over its run of
  // bonds and stored once, which breaks the store-to-load chain through f[i1]
  int cur = -1;
  double fx1 = 0.0, fy1 = 0.0, fz1 = 0.0, q1 = 0.0;
  auto flush = [&]() {
    if (cur >= 0 && (NEWTON_BOND || cur < nlocal)) {
      f[cur].x += fx1;
      f[cur].y += fy1;
      if (!TWO_D) f[cur].z += fz1;
      sink.add(cur, q1);
    }
    fx1 = fy1 = fz1 = q1 = 0.0;
  };

  // one bond's force and heat (q) to its two atoms
  auto deposit = [&](int i1, int i2, double delx, double dely, double delz, double fbond,
                     double q) {
    if (i1 != cur) {
      flush();
      cur = i1;
    }
    fx1 += delx * fbond;
    fy1 += dely * fbond;
    if (!TWO_D) fz1 += delz * fbond;
    q1 += q;
    if (NEWTON_BOND || i2 < nlocal) {
      f[i2].x -= delx * fbond;
      f[i2].y -= dely * fbond;
      if (!TWO_D) f[i2].z -= delz * fbond;
      sink.add(i2, q);
    }
  };

  // the seed's cuts to make in this evaluation (cut_bond_at), in bond list order
  const int npending = (int) cuts_pending.size();
  int pc = 0, qc = 0;

  for (int n0 = 0; n0 < nbondlist; n0 += SIZE) {
    const int nb = std::min(SIZE, nbondlist - n0);

    // (1) gather, without branches: a broken bond (type <= 0) takes the coefficients of
    // row 0, no force and no break, and (3) skips it; the lanes past the list's end get
    // a unit bond.  With one K, r0 and eta0 for all types their columns stay as filled
    // above, and only u_th is gathered.
    if (uniform) {
      for (int j = 0; j < nb; j++) {
        const int n = n0 + j;
        const int type = bondlist[n].t;
        gather_xv(j, bondlist[n].a, bondlist[n].b);
        b.uth[j] = coef[type > 0 ? type : 0].uth;
      }
    } else {
      for (int j = 0; j < nb; j++) {
        const int n = n0 + j;
        const int type = bondlist[n].t;
        gather_xv(j, bondlist[n].a, bondlist[n].b);
        const Coef &c = coef[type > 0 ? type : 0];
        b.k[j] = c.k;
        b.r0[j] = c.r0;
        b.eta[j] = c.eta;
        b.uth[j] = c.uth;
      }
    }
    // the seed's cuts of this block: they take the bond-by-bond path below
    const int pc0 = pc;
    while (pc < npending && cuts_pending[pc].first < n0 + nb) pc++;
    for (int j = nb; j < SIZE; j++) {
      b.dx[j] = 1.0;
      b.dy[j] = b.dz[j] = b.dvx[j] = b.dvy[j] = b.dvz[j] = 0.0;
      b.ddx[j] = b.ddy[j] = 0.0;
      b.uth[j] = INFINITY;
    }

    // (2) the arithmetic, packed
    const int beyond = terms(b, mode == BREAK_BOTH, -hdtw);

    // (3) bond by bond, in the order of the list; most blocks on most steps have no
    // break and no tally: their forces and heat are deposited as they are
    if (!beyond && !EVFLAG && !VDAMP && pc == pc0) {
      for (int j = 0; j < nb; j++) {
        const int n = n0 + j;
        if (bondlist[n].t <= 0) continue;
        deposit(bondlist[n].a, bondlist[n].b, b.dx[j], b.dy[j], TWO_D ? 0.0 : b.dz[j],
                b.fbond[j], b.q[j]);
      }
      continue;
    }
    for (int j = 0; j < nb; j++) {
      const int n = n0 + j;
      const int type = bondlist[n].t;
      double cut_delay = -1.0;
      if (qc < npending && cuts_pending[qc].first == n) cut_delay = cuts_pending[qc++].second;
      if (type <= 0) continue;
      const int i1 = bondlist[n].a, i2 = bondlist[n].b;
      const double r = b.r[j], dr = b.dr[j], rdv = b.rdv[j];
      const double fel = b.fel[j], fdmp = b.fdmp[j];
      const double delx = b.dx[j], dely = b.dy[j], delz = TWO_D ? 0.0 : b.dz[j];

      // w: the weight of this evaluation's force, 1 but in the step a bond breaks; a
      // bond breaks at the earlier of the seed's cut (cut_bond_at: delay known) and the
      // crossing of its threshold
      double w = 1.0, delay = cut_delay;
      if (mode != BREAK_OFF) {
        const double s = (mode == BREAK_BOTH) ? fabs(dr) : dr;
        if (s > uu[type]) {
          if (!cross) {
            process_broken(n, i1, i2, r, dr, 0);
            continue;
          }
          // the stretch crossed u_th a time delay before this evaluation (x moved at
          // the half-step velocity through the step); in velocity Verlet's force
          // intervals the bond's last full force acted until dt/2 before now, so this
          // one acts with the weight 1/2 - delay/dt in [-1/2, 1/2]: the bond's impulse
          // ends at the crossing, not at the step after it
          // (predicted Verlet: the rate at the prediction, v(n) + O(dt^2), the slope of a
          // Taylor step back from now; the secant at v(n-1/2) gave terminal velocities
          // 2-3 times as far from the converged one in the window scene)
          const double sdot = ((mode == BREAK_BOTH && dr < 0.0) ? -rdv : rdv) / r;
          delay = std::max(delay, sdot > 0.0 ? std::min((s - uu[type]) / sdot, dt) : 0.5 * dt);
        }
      }
      if (delay >= 0.0) w = 0.5 - delay / dt;

      // with w = 1 these are the packed fbond and q, bit for bit
      const double fbond = (fel + fdmp) * w;
      deposit(i1, i2, delx, dely, delz, fbond, pred ? w * b.q[j] : -hdtw * w * fdmp * rdv);

      // a bond that breaks now is gone from the state at this step: its energy goes to
      // the books (process_broken) and its last partial force to no stress, as without
      // substep
      if (EVFLAG && delay < 0.0) {
        const double ebond = eflag_either ? 0.5 * kk[type] * dr * dr : 0.0;
        ev_tally(i1, i2, nlocal, NEWTON_BOND, ebond, virial_elastic ? fel : fbond, delx, dely,
                 delz);
      }

      if (VDAMP && delay < 0.0) {
        // same convention as the bond part of compute stress/atom: half the pair virial
        // per atom
        const double h = 0.5 * fdmp;
        const double vxx = h * delx * delx, vyy = h * dely * dely, vzz = h * delz * delz;
        const double vxy = h * delx * dely, vxz = h * delx * delz, vyz = h * dely * delz;
        if (NEWTON_BOND || i1 < nlocal) {
          double *a = vdamp[i1];
          a[0] += vxx; a[1] += vyy; a[2] += vzz; a[3] += vxy; a[4] += vxz; a[5] += vyz;
        }
        if (NEWTON_BOND || i2 < nlocal) {
          double *a = vdamp[i2];
          a[0] += vxx; a[1] += vyy; a[2] += vzz; a[3] += vxy; a[4] += vxz; a[5] += vyz;
        }
      }
      if (delay >= 0.0) {
        const double f1[3] = {delx * fbond, dely * fbond, delz * fbond};
        process_broken(n, i1, i2, r, dr, cut_delay >= 0.0, delay, f1);
      }
    }
  }
  flush();
  cuts_pending.clear();
}

/* ----------------------------------------------------------------------
   the seed's cut: bond n of the bond list breaks now, whatever its stretch
------------------------------------------------------------------------- */

void BondKelvinBreak::cut_bond(int n)
{
  int **bondlist = neighbor->bondlist;
  const int i1 = bondlist[n][0], i2 = bondlist[n][1], type = bondlist[n][2];
  if (type <= 0) return;
  double **x = atom->x;
  const double dx = x[i1][0] - x[i2][0], dy = x[i1][1] - x[i2][1], dz = x[i1][2] - x[i2][2];
  const double r = sqrt(dx * dx + dy * dy + dz * dz);
  process_broken(n, i1, i2, r, r - r0[type], 1);
}

/* ----------------------------------------------------------------------
   breaks (and the seed's timed cuts) are placed inside the step in this
   evaluation: substep yes, in a step of velocity Verlet (the setup evaluation
   and Heun's stages break by the plain rule)
------------------------------------------------------------------------- */

int BondKelvinBreak::crossing_now() const
{
  return substep && !update->setupflag && KelvinScheme::is_verlet(accounts->stage());
}

void BondKelvinBreak::cut_bond_at(int n, double delay)
{
  if (neighbor->bondlist[n][2] <= 0) return;
  if (!crossing_now()) {
    cut_bond(n);
    return;
  }
  if (!cuts_pending.empty() && cuts_pending.back().first >= n)
    error->one(FLERR, "Bond style kelvin/break: cuts must come in bond list order");
  cuts_pending.emplace_back(n, std::min(std::max(0.0, delay), update->dt));
}

/* ----------------------------------------------------------------------
   remove bond n for good: type 0 in the bond list and in the atom arrays
   of every local atom that stores it, then tell the listeners.  With
   newton_bond off a bond across ranks is computed on both, from identical
   coordinates, so both ranks reach the same decision and each clears its
   own copy; the record says which one records it (the computing rank with
   newton_bond on, the owner of the lower ID with it off).
------------------------------------------------------------------------- */

void BondKelvinBreak::process_broken(int n, int i1, int i2, double r, double dr, int cut,
                                     double delay, const double *f1)
{
  int **bondlist = neighbor->bondlist;
  const int type = bondlist[n][2];
  bondlist[n][2] = 0;

  const int nlocal = atom->nlocal;
  const int newton_bond = force->newton_bond;
  tagint *tag = atom->tag;
  int *num_bond = atom->num_bond;
  int **bond_type = atom->bond_type;
  tagint **bond_atom = atom->bond_atom;

  const int ends[2] = {i1, i2};
  const tagint other[2] = {tag[i2], tag[i1]};
  for (int e = 0; e < 2; e++) {
    const int i = ends[e];
    if (i >= nlocal) continue;
    for (int m = 0; m < num_bond[i]; m++)
      if (bond_atom[i][m] == other[e] && bond_type[i][m] > 0) {
        bond_type[i][m] = 0;
        break;
      }
  }

  // books: the spring energy leaves the system.  Velocity Verlet has applied the bond's
  // last force for one half kick only, i.e. the spring did work for half of the last
  // step: the energy that leaves is the mean of U at the last two evaluations,
  // U(r) - K dr (dr/dt) dt/2 to second order, with dr/dt = n.(v_i - v_j) at the
  // half step.  With the sub-step crossing the bond acted until the crossing, a time
  // delay before now: U(r) - K dr (dr/dt) delay, i.e. U at the crossing.  A bond
  // broken in setup had done no work: U(r).  The dashpot's last
  // evaluation drove two half kicks but the books assumed a next evaluation would
  // close it (FixKelvinBreakAccounts::setup_pre_force): what it still owes goes on now.
  double **x = atom->x;
  double **v = atom->v;
  const int stage = accounts->stage();
  double ub = 0.5 * k[type] * dr * dr;
  double qb = 0.0;
  if (!update->setupflag && KelvinScheme::half_kick_at_break(stage)) {
    double vn = 0.0;
    for (int c = 0; c < 3; c++) vn += (x[i1][c] - x[i2][c]) * (v[i1][c] - v[i2][c]);
    vn /= r;
    const double h = update->dt;
    ub -= k[type] * dr * vn * (delay >= 0.0 ? delay : 0.5 * h);
    qb = KelvinScheme::dashpot_owed_at_break(stage) * eta0[type] * vn * vn * h;
  }

  KelvinBreakRecord rec;
  const int lo = (tag[i1] < tag[i2]) ? i1 : i2;
  const int hi = (lo == i1) ? i2 : i1;
  rec.i1 = i1;
  rec.i2 = i2;
  rec.lo = tag[lo];
  rec.hi = tag[hi];
  rec.lo_local = lo < nlocal;
  rec.record = newton_bond || lo < nlocal;
  rec.type = type;
  rec.cut = cut;
  for (int c = 0; c < 3; c++) rec.xmid[c] = 0.5 * (x[lo][c] + x[hi][c]);
  rec.dr = dr;
  rec.energy = ub;
  rec.heat = qb;
  rec.delay = delay >= 0.0 ? delay : 0.0;
  // f1: the force on i1 (deposit's convention), -f1 on i2
  for (int c = 0; c < 3; c++) rec.flo[c] = f1 ? (lo == i1 ? f1[c] : -f1[c]) : 0.0;
  for (auto l : listeners) l->bond_broken(rec);
}

/* ---------------------------------------------------------------------- */

void BondKelvinBreak::allocate()
{
  allocated = 1;
  const int np1 = atom->nbondtypes + 1;
  memory->create(k, np1, "kelvin/break:k");
  memory->create(r0, np1, "kelvin/break:r0");
  memory->create(eta0, np1, "kelvin/break:eta0");
  memory->create(uth, np1, "kelvin/break:u_th");
  memory->create(setflag, np1, "kelvin/break:setflag");
  for (int i = 1; i < np1; i++) setflag[i] = 0;
}

/* ----------------------------------------------------------------------
   bond_style kelvin/break [break both|tension|off] [virial total|elastic] [substep yes|no]
                           [simd yes|no]
------------------------------------------------------------------------- */

// the yes/no value of keyword arg[iarg]
int BondKelvinBreak::yes_no(int narg, char **arg, int iarg)
{
  if (iarg + 1 >= narg)
    error->all(FLERR, "Bond style kelvin/break: keyword {} needs a value: yes or no", arg[iarg]);
  if (strcmp(arg[iarg + 1], "yes") == 0) return 1;
  if (strcmp(arg[iarg + 1], "no") == 0) return 0;
  error->all(FLERR, "Bond style kelvin/break: {} = {} is not allowed; use yes or no", arg[iarg],
             arg[iarg + 1]);
  return 0;
}

void BondKelvinBreak::settings(int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "break") == 0) {
      if (iarg + 1 >= narg)
        error->all(FLERR, "Bond style kelvin/break: keyword break needs a value: both, tension or off");
      if (strcmp(arg[iarg + 1], "both") == 0) break_mode = BREAK_BOTH;
      else if (strcmp(arg[iarg + 1], "tension") == 0) break_mode = BREAK_TENSION;
      else if (strcmp(arg[iarg + 1], "off") == 0 || strcmp(arg[iarg + 1], "no") == 0)
        break_mode = BREAK_OFF;
      else
        error->all(FLERR, "Bond style kelvin/break: break = {} is not allowed; use both, tension or off",
                   arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "virial") == 0) {
      if (iarg + 1 >= narg)
        error->all(FLERR, "Bond style kelvin/break: keyword virial needs a value: total or elastic");
      if (strcmp(arg[iarg + 1], "total") == 0) virial_elastic = 0;
      else if (strcmp(arg[iarg + 1], "elastic") == 0) virial_elastic = 1;
      else
        error->all(FLERR, "Bond style kelvin/break: virial = {} is not allowed; use total or elastic",
                   arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "substep") == 0) {
      substep = yes_no(narg, arg, iarg);
      iarg += 2;
    } else if (strcmp(arg[iarg], "simd") == 0) {
      simd = yes_no(narg, arg, iarg);
      iarg += 2;
    } else {
      error->all(FLERR,
                 "Bond style kelvin/break: unknown keyword {}; allowed keywords are break, "
                 "virial, substep and simd",
                 arg[iarg]);
    }
  }
}

/* ----------------------------------------------------------------------
   bond_coeff N K r0 eta0 u_th
------------------------------------------------------------------------- */

void BondKelvinBreak::coeff(int narg, char **arg)
{
  if (narg != 5)
    error->all(FLERR,
               "Incorrect args for bond coefficients: bond_coeff for kelvin/break takes "
               "4 values after the type (K r0 eta0 u_th), got {}",
               narg - 1);
  if (!allocated) allocate();

  int ilo, ihi;
  utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, ilo, ihi, error);

  const double k_one = utils::numeric(FLERR, arg[1], false, lmp);
  const double r0_one = utils::numeric(FLERR, arg[2], false, lmp);
  const double eta0_one = utils::numeric(FLERR, arg[3], false, lmp);
  // u_th "none": the bond never breaks (bonds that hold the grips, or all but the crack
  // line's in a study of the crack line alone)
  const bool unbreakable = strcmp(arg[4], "none") == 0;
  const double uth_one = unbreakable ? INFINITY : utils::numeric(FLERR, arg[4], false, lmp);

  if (!(k_one > 0.0))
    error->all(FLERR, "Bond coeff kelvin/break: K = {} is out of range; need K > 0", arg[1]);
  if (!(r0_one > 0.0))
    error->all(FLERR, "Bond coeff kelvin/break: r0 = {} is out of range; need r0 > 0", arg[2]);
  if (!(eta0_one >= 0.0))
    error->all(FLERR, "Bond coeff kelvin/break: eta0 = {} is out of range; need eta0 >= 0", arg[3]);
  if (!unbreakable && (!(uth_one >= 0.0) || !std::isfinite(uth_one)))
    error->all(FLERR, "Bond coeff kelvin/break: u_th = {} is out of range; need 0 <= u_th < inf, "
               "or none (never breaks)", arg[4]);

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    k[i] = k_one;
    r0[i] = r0_one;
    eta0[i] = eta0_one;
    uth[i] = uth_one;
    setflag[i] = 1;
    count++;
  }
  if (count == 0) error->all(FLERR, "Incorrect args for bond coefficients: no bond type matched {}", arg[0]);
}

/* ---------------------------------------------------------------------- */

void BondKelvinBreak::init_style()
{
  const char *name = nullptr;
  terms_fn = KelvinBlock::select(simd, domain->dimension == 2, 0, &name);
  terms_fn_pred = KelvinBlock::select(simd, domain->dimension == 2, 1, &name);
  if (name != terms_name && comm->me == 0)
    utils::logmesg(lmp, "bond style kelvin/break: {} bond kernel\n", name);
  terms_name = name;

  // the coefficients by type as the gather reads them (set by bond_coeff, read_restart;
  // LAMMPS initializes the bond style after either): row 0 for broken bonds (no force,
  // never breaks), u_th infinite with break off
  const int ntypes = atom->nbondtypes;
  lane_coef.resize(ntypes + 1);
  lane_coef[0] = Coef{0.0, 1.0, 0.0, INFINITY};
  for (int t = 1; t <= ntypes; t++)
    lane_coef[t] = Coef{k[t], r0[t], eta0[t], break_mode == BREAK_OFF ? INFINITY : uth[t]};
  coef_uniform = ntypes >= 1;
  for (int t = 2; t <= ntypes; t++)
    if (k[t] != k[1] || r0[t] != r0[1] || eta0[t] != eta0[1]) coef_uniform = 0;

  cuts_pending.clear();    // a run interrupted between the seed's pre_force and the bonds

  if (!comm->ghost_velocity)
    error->all(FLERR,
               "Bond style kelvin/break needs ghost atom velocities for its dashpots: "
               "add 'comm_modify vel yes' before the run");

  // the bond owns its books: made here, or kept from a restart (the same id)
  auto fix = vccompat::get_fix_by_id(modify, accounts_id);
  if (fix && strcmp(fix->style, "KELVIN/BREAK/ACCOUNTS") != 0)
    error->all(FLERR, "Bond style kelvin/break: fix ID {} is reserved for its energy books", accounts_id);
  if (!fix) fix = modify->add_fix(fmt::format("{} all KELVIN/BREAK/ACCOUNTS", accounts_id));
  accounts = dynamic_cast<FixKelvinBreakAccounts *>(fix);
  if (!accounts) error->all(FLERR, "Bond style kelvin/break: could not create its energy books");

  // listeners of the break hook: the books first, then the fixes that listen, in the
  // order of the input script
  listeners.clear();
  listeners.push_back(accounts);
  for (auto f : vccompat::get_fix_list(modify)) {
    auto l = dynamic_cast<KelvinBreakListener *>(f);
    if (l && f != accounts) listeners.push_back(l);
  }
  // a hint, once: the deck of the doc page's example runs 1.25x faster with fix nve/2d
  // (benchmarks/PLAIN.md of viscocrack), which LAMMPS's own fixes cannot give
  if (!hinted && comm->me == 0 && domain->dimension == 2 &&
      !vccompat::get_fix_by_style(modify, "^nve$").empty() &&
      !vccompat::get_fix_by_style(modify, "^enforce2d$").empty()) {
    utils::logmesg(lmp, "bond style kelvin/break: fix nve/2d integrates as fix nve + fix "
                        "enforce2d do, in one pass without z (about 1.25x faster in a 2d "
                        "lattice; see the speed section of its doc page)\n");
    hinted = 1;
  }
  if (vccompat::get_fix_by_style(modify, "^kelvin/break/events$").size() > 1)
    error->all(FLERR, "Bond style kelvin/break: at most one fix kelvin/break/events is allowed");
  if (vccompat::get_fix_by_style(modify, "^kelvin/break/seed$").size() > 1)
    error->all(FLERR, "Bond style kelvin/break: at most one fix kelvin/break/seed is allowed");
}

/* ----------------------------------------------------------------------
   used by the communication cutoff when there is no pair style: ghosts
   must reach a bond stretched to r0 + u_th (LAMMPS multiplies by 1.5)
------------------------------------------------------------------------- */

double BondKelvinBreak::equilibrium_distance(int i)
{
  // an intact bond is never longer than r0 + u_th: the ghost shell (1.5 x this +
  // skin) then covers exactly that plus the skin, as BPM styles do
  if (break_mode == BREAK_OFF || !std::isfinite(uth[i])) return r0[i];
  return (r0[i] + uth[i]) / 1.5;
}

/* ---------------------------------------------------------------------- */

void BondKelvinBreak::write_restart(FILE *fp)
{
  const int n = atom->nbondtypes;
  fwrite(&break_mode, sizeof(int), 1, fp);
  fwrite(&virial_elastic, sizeof(int), 1, fp);
  fwrite(&substep, sizeof(int), 1, fp);
  fwrite(&k[1], sizeof(double), n, fp);
  fwrite(&r0[1], sizeof(double), n, fp);
  fwrite(&eta0[1], sizeof(double), n, fp);
  fwrite(&uth[1], sizeof(double), n, fp);
}

/* ---------------------------------------------------------------------- */

void BondKelvinBreak::read_restart(FILE *fp)
{
  allocate();
  const int n = atom->nbondtypes;
  if (comm->me == 0) {
    utils::sfread(FLERR, &break_mode, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &virial_elastic, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &substep, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &k[1], sizeof(double), n, fp, nullptr, error);
    utils::sfread(FLERR, &r0[1], sizeof(double), n, fp, nullptr, error);
    utils::sfread(FLERR, &eta0[1], sizeof(double), n, fp, nullptr, error);
    utils::sfread(FLERR, &uth[1], sizeof(double), n, fp, nullptr, error);
  }
  MPI_Bcast(&break_mode, 1, MPI_INT, 0, world);
  MPI_Bcast(&virial_elastic, 1, MPI_INT, 0, world);
  MPI_Bcast(&substep, 1, MPI_INT, 0, world);
  MPI_Bcast(&k[1], n, MPI_DOUBLE, 0, world);
  MPI_Bcast(&r0[1], n, MPI_DOUBLE, 0, world);
  MPI_Bcast(&eta0[1], n, MPI_DOUBLE, 0, world);
  MPI_Bcast(&uth[1], n, MPI_DOUBLE, 0, world);
  for (int i = 1; i <= n; i++) setflag[i] = 1;
}

/* ---------------------------------------------------------------------- */

void BondKelvinBreak::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->nbondtypes; i++)
    if (std::isfinite(uth[i]))
      fprintf(fp, "%d %.17g %.17g %.17g %.17g\n", i, k[i], r0[i], eta0[i], uth[i]);
    else
      fprintf(fp, "%d %.17g %.17g %.17g none\n", i, k[i], r0[i], eta0[i]);
}

/* ----------------------------------------------------------------------
   spring part only: single() gets no velocities (bond_write passes atom
   types, not atom indices), so the dashpot force is not included.
   svector: r0 and the stretch as a fraction of the threshold (LAMMPS from
   3 Nov 2022: the extras of compute bond/local).
------------------------------------------------------------------------- */

double BondKelvinBreak::single(int type, double rsq, int /*i*/, int /*j*/, double &fforce)
{
  fforce = 0.0;
#if VISCOCRACK_HAVE_BOND_SVECTOR
  svector[0] = svector[1] = 0.0;
#endif
  if (type <= 0) return 0.0;
  const double r = sqrt(rsq);
  const double dr = r - r0[type];
#if VISCOCRACK_HAVE_BOND_SVECTOR
  svector[0] = r0[type];
  svector[1] = (uth[type] > 0.0 && std::isfinite(uth[type])) ? dr / uth[type] : 0.0;
#endif
  if (r > 0.0) fforce = -k[type] * dr / r;
  return 0.5 * k[type] * dr * dr;
}

/* ---------------------------------------------------------------------- */

void *BondKelvinBreak::extract(const char *str, int &dim)
{
  dim = 1;
  if (strcmp(str, "k") == 0) return (void *) k;
  if (strcmp(str, "r0") == 0) return (void *) r0;
  if (strcmp(str, "eta0") == 0) return (void *) eta0;
  if (strcmp(str, "u_th") == 0) return (void *) uth;
  return nullptr;
}

/* ---------------------------------------------------------------------- */

double BondKelvinBreak::memory_usage()
{
  double bytes = Bond::memory_usage();
  bytes += 4.0 * (atom->nbondtypes + 1) * sizeof(double);
  bytes += 6.0 * nmax_vdamp * sizeof(double);
  return bytes;
}
