#pragma once
// The pressure moments and profiles of one pitch: what the model computes and the DEM measures, so
// that both (and the LIGGGHTS bridge) share these types without depending on each other.

#include <vector>

namespace screwflow {

// Pressure moments per unit dtheta (docs/physics.md "Pressure moments"):
//   Pb_k = int_0^p zeta^k P_b dzeta, Ps_k likewise (k = 0, 1),
//   Plw_k = int_{r_s}^{r_b} r^k P_lw dr, Ptw_k likewise (k = 0, 1, 2),
//   pbar = the side-face normal-pressure resultant (the paper's P-bar).
// Units: Pa m^(k+1) (scaled results use a mean barrel pressure of 1).
struct PressureMoments {
  double pb0 = 0, pb1 = 0;
  double ps0 = 0, ps1 = 0;
  double plw0 = 0, plw1 = 0, plw2 = 0;
  double ptw0 = 0, ptw1 = 0, ptw2 = 0;
  double pbar = 0;
};

// Nodal pressures, piecewise linear between nodes. zeta is the axial depth below the leading flight
// (0 ... p); r runs from r_s to r_b on the flights.
struct PressureProfiles {
  std::vector<double> zeta_m;  // nodes on barrel and shaft
  std::vector<double> barrel;
  std::vector<double> shaft;
  std::vector<double> r_m;       // nodes on the flights
  std::vector<double> leading;   // P_lw(r)
  std::vector<double> trailing;  // P_tw(r), the pushing flight
};

// Resultants of the tractions on a side face theta = const of one pitch, per unit dtheta
// (docs/physics.md "Side faces"), sigma the stress (tension positive), integrals over the face's
// dr dzeta: pbar = int -sigma_tt (the paper's P-bar), zbar = int -zeta sigma_tt,
// sr00 = int sigma_rt, sr01_sz10 = int (zeta sigma_rt + r sigma_zt). The rigid-plug model infers
// them from its balances (side_resultants in model/balances.hpp); the sheared field integrates them.
struct SideResultants {
  double pbar = 0, zbar = 0, sr00 = 0, sr01_sz10 = 0;
};

}  // namespace screwflow
