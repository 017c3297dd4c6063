/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - bond style kelvin/break

   Harmonic spring with a dashpot along the bond (a Kelvin-Voigt element)
   that breaks irreversibly once |r - r0| exceeds a threshold.
   Documentation: bond_kelvin_break.rst
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_BOND_KELVIN_BREAK_H
#define VISCOCRACK_BOND_KELVIN_BREAK_H

#include "bond.h"

#include <memory>
#include <vector>

namespace LAMMPS_NS {

class FixKelvinBreakAccounts;
class KelvinBreakListener;

// the bond loop's arithmetic, a block of bonds at a time in packed lanes (AVX2 where the
// CPU has it, chosen at run time; the generic build gives the same bits)
namespace KelvinBlock {
  constexpr int SIZE = 32;
  struct alignas(32) Block {
    double dx[SIZE], dy[SIZE], dz[SIZE], dvx[SIZE], dvy[SIZE], dvz[SIZE];    // in
    double ddx[SIZE], ddy[SIZE];    // in, predicted Verlet (2d): see terms_body
    double k[SIZE], r0[SIZE], eta[SIZE], uth[SIZE];                          // in
    double r[SIZE], dr[SIZE], rdv[SIZE], fel[SIZE], fdmp[SIZE];              // out
    double fbond[SIZE], q[SIZE];    // out: force / r and heat of an intact bond
    double start;                   // in, predicted Verlet: 1 in the first step of a run
  };
  // fills the block's out columns; returns nonzero if a bond is beyond its threshold
  // (both: |dr| counts, else dr); nhdtw: minus the heat weight of this evaluation
  using TermsFn = int (*)(Block &, int both, double nhdtw);
  // simd 0: the generic build; pred: the heat of predicted Verlet (dd columns read; 2d
  // only, nullptr in 3d); name: "avx2" or "generic"
  TermsFn select(int simd, int two_d, int pred, const char **name);
}    // namespace KelvinBlock

class BondKelvinBreak : public Bond {
 public:
  enum { BREAK_OFF = 0, BREAK_BOTH = 1, BREAK_TENSION = 2 };

  BondKelvinBreak(class LAMMPS *);
  ~BondKelvinBreak() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double equilibrium_distance(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;
  double single(int, double, int, int, double &) override;
  void *extract(const char *, int &) override;
  double memory_usage() override;

  static const char *const accounts_id;

  // break bond n of the neighbor bond list now, as the seed's cut (fix kelvin/break/seed)
  void cut_bond(int n);
  // the seed's cut at a time delay (0 <= delay <= dt) before the coming force evaluation:
  // with substep yes and velocity Verlet that evaluation gives the bond's force the
  // weight of a threshold crossing at that time, then breaks it; else as cut_bond
  void cut_bond_at(int n, double delay);
  // this evaluation places breaks inside the step (substep yes, velocity Verlet's steps)
  int crossing_now() const;
  int substep_on() const { return substep; }
  // compute kelvin/break/atom asks for the per-atom dashpot virial; it is valid on the
  // steps LAMMPS tallies per-atom virials (nullptr otherwise): xx yy zz xy xz yz
  void request_dashpot_virial() { damp_virial_request = 1; }
  double *const *dashpot_virial() const { return vdamp_valid ? vdamp : nullptr; }
  // compute kelvin/break/stretch asks for the largest stretch of the intact bonds of
  // each type, kept over every force evaluation until it takes them (take_stretch)
  void request_stretch_watch() { watch = 1; }
  struct StretchMax {
    double absval, absx, absy;    // largest |r - r0| and the bond's midpoint then
    double ten, tenx, teny;       // largest r - r0 (tension) and its midpoint
    bigint abs_step, ten_step;    // steps they were reached
  };
  // this rank's maxima by bond type since the last call [1..nbondtypes]; resets them
  void take_stretch(std::vector<StretchMax> &out);

 protected:
  int break_mode;        // BREAK_OFF, BREAK_BOTH or BREAK_TENSION
  int virial_elastic;    // 1: virial/stress from the spring force only
  int substep;           // 1: a bond acts for the part of its last step before the crossing
  int simd;              // 1: packed arithmetic where the CPU has it (keyword simd)
  std::unique_ptr<KelvinBlock::Block> block;
  struct Coef { double k, r0, eta, uth; };
  std::vector<Coef> lane_coef;    // [0..nbondtypes], row 0 for broken bonds
  int coef_uniform;               // 1: every type has the same K, r0 and eta0
  KelvinBlock::TermsFn terms_fn, terms_fn_pred;
  const char *terms_name;
  int damp_virial_request;
  double **vdamp;        // per-atom damping virial (xx yy zz xy xz yz)
  int nmax_vdamp;
  int vdamp_valid;       // 1 if vdamp holds this step's values
  int watch;
  std::vector<StretchMax> stretch_max;
  std::vector<std::pair<int, double>> cuts_pending;    // (bond list index, delay), ascending
  int hinted = 0;    // the fix nve/2d hint is printed (once per bond style)
  double *k, *r0, *eta0, *uth;
  FixKelvinBreakAccounts *accounts;                // the energy books (owned: made in init_style)
  std::vector<KelvinBreakListener *> listeners;    // told of every broken bond, books first

  void allocate();
  int yes_no(int narg, char **arg, int iarg);
  // the one break hook: remove bond n for good and tell every listener
  // delay: time from the threshold crossing to this evaluation (substep), < 0 if unknown
  void process_broken(int n, int i1, int i2, double r, double dr, int cut, double delay = -1.0,
                      const double *f1 = nullptr);
  template <int EVFLAG, int NEWTON_BOND, int VDAMP, int TWO_D> void eval();
  void watch_stretch();
};

}    // namespace LAMMPS_NS

#endif
