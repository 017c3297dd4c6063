/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - the integrator weights of the energy books, in one place

   Velocity Verlet (fix nve, nve/2d) evaluates the dashpots once per step at
   the half-step velocity, fix nve/2d predict yes at the predicted velocity
   v(n+1/2) + dt/2 f(n)/m = v(n+1) + O(dt^2); fix heun evaluates all forces
   twice per step, at
   the predictor (x*, v*) and at the end of the step (x', v').  The books of
   bond style kelvin/break weigh each evaluation accordingly (the derivation
   is in docs/energy_books.md):

   - dashpot work of one evaluation: weight * dt * P, P = eta0 (n.dv)^2;
   - pending: the part of the last evaluation the books do not count yet
     when they are read (Verlet 1/4: it is booked 3/4 + 1/4; predicted
     Verlet 1/2: an evaluation at v(n) does the work of its two half kicks,
     one of which is still to come; Heun: the end evaluation belongs to the
     next step and is pending whole);
   - a bond that breaks: the spring did work over half of the last step
     (Verlet, Heun predictor) or over all of it (Heun end), and under Verlet
     the dashpot's last evaluation still owes dt/4 P (predicted Verlet: none,
     both half kicks of that evaluation have been made).
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_KELVIN_SCHEME_H
#define VISCOCRACK_KELVIN_SCHEME_H

namespace LAMMPS_NS {
namespace KelvinScheme {

  enum Stage { VERLET = 0, HEUN_PREDICTOR = 1, HEUN_END = 2, VERLET_PREDICT = 3 };

  // one evaluation per step between the two half kicks (the sub-step crossing needs it)
  inline bool is_verlet(int stage) { return stage == VERLET || stage == VERLET_PREDICT; }

  // weight of one force evaluation in the dashpot work (times dt)
  inline double evaluation_weight(int stage) { return is_verlet(stage) ? 1.0 : 0.5; }

  // fraction of the latest evaluation not yet booked when the books are read
  inline double pending_weight(int stage)
  {
    return stage == VERLET ? 0.25 : (stage == VERLET_PREDICT ? 0.5 : 1.0);
  }

  // the spring did work over half of the last step when the bond breaks now
  inline bool half_kick_at_break(int stage) { return stage != HEUN_END; }

  // the dashpot's last evaluation still owes dt/4 of its power when the bond breaks
  inline double dashpot_owed_at_break(int stage) { return stage == VERLET ? 0.25 : 0.0; }

}    // namespace KelvinScheme
}    // namespace LAMMPS_NS

#endif
