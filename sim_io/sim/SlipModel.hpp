#pragma once
// Per-class slip ground truth for the simulator: slip-versus-slope curves derived from the
// Wong-Reece / Mohr-Coulomb soil parameters (docs/science.md §8; derivation in docs/formats.md).
//   slip_x(pitch)  uphill: sigmoid in pitch, anchored so that dry sand gives 20% at 10° and 91% at
//                  20° (tilt-table figures quoted by the thesis); the 50% pitch of other classes
//                  scales with the traction angle atan(tan φ + c·A/W); the width with sqrt(K).
//                  downhill: flat + down_k·pitch (skid, negative slip).
//   slip_y(roll)   lateral: lat_k · roll_deg · (1 + max(slip_x,0)/100)   (rover slides downhill)
//   slip_yaw(roll) yaw_k · roll_deg (percent of rad per m of commanded forward motion)
// All values are percent of commanded forward motion (docs/science.md §1).
#include <string>

namespace slipnav::sim {

struct SoilParams {
  std::string name;
  double phi_deg = 30;   // internal friction angle
  double c_kpa = 1;      // cohesion
  double K_mm = 15;      // shear deformation modulus
  double n = 1, kc = 1, kphi = 1000;  // pressure-sinkage (documentation; sinkage not simulated)
};

struct ClassSlip {
  double p50_deg = 20;     // pitch of 50% of the way to smax
  double width_deg = 3;    // sigmoid width
  double smax_pct = 100;
  double flat_pct = 3;     // slip on level ground (rolling resistance / compaction)
  double down_k = 0.6;     // % per degree of downhill pitch (negative slip)
  double lat_k = 0.8;      // % per degree of roll
  double yaw_k = 0.15;     // % (rad/m) per degree of roll
  double noise_pct = 2;    // sigma of the slowly varying noise on slip X (Y, yaw: half)
};

// Derives the curve parameters from the soil (wheel load in N, contact area in m^2).
ClassSlip derive_class_slip(const SoilParams& soil, double flat_pct, double noise_pct, double wheel_load_n,
                            double contact_area_m2);

struct SlipPct {
  double x = 0, y = 0, yaw = 0;
};
SlipPct model_slip(const ClassSlip& c, double pitch_rad, double roll_rad);

}  // namespace slipnav::sim
