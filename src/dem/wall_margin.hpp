#pragma once
// The wall margins of System::finish_forces: what a slot's last wall test proved about its
// distance to the walls, and the test that lets a later step skip the wall tests.
//
// A cylinder gap is 1-Lipschitz in the centre; the flight's lower bound (flight_distance_bound)
// too, and it moves by at most h |omega| dt a rotation step (h the lead, m). So no wall is within
// R of a centre x when |x - x_ref| + R + eps < cyl and |x - x_ref| + R + eps + h |omega dt| n <
// flight, n the rotation steps since the margins were set; eps (1e-9 of the box) covers the
// rounding of these sums and squares. The skipped tests would have found no contact, so the
// results are the same to the bit.
//
// The stamp holds the low 32 bits of the rotation step, so n = now - stamp modulo 2^32 is the true
// count only while n < 2^32. Two rules keep it so: a margin is set with a flight bound of at most
// h |omega dt| 2^31, so that it excludes nothing from n = 2^31 on (the slot is then tested and
// stamped anew: no margin in use is older than 2^31 steps); and the rotation step only moves
// forward (System::restore discards the margins). Without rotation (h |omega dt| = 0) n does
// not enter and a margin lives for ever.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace screwflow::dem {

// What finish_forces knows of one slot's walls: at the reference point (x, y, z) (m, single
// precision) and screw rotation step `stamp` (the low 32 bits), the cylinders (barrel, shaft) were
// at least `cyl` and the flight at least `flight` away (m, rounded down, already less the distance
// from the centre then to the reference point). Pure geometry, whichever particle is in the slot:
// zeros (no margin) until first set.
struct WallMargin {
  float x = 0, y = 0, z = 0;
  float cyl = 0, flight = 0;
  std::uint32_t stamp = 0;
};

// The largest float not above v (v itself when representable; infinity stays infinity).
inline float float_below(double v) {
  float f = static_cast<float>(v);
  if (static_cast<double>(f) > v) {
    // std::nextafter(f, -infinity) on the bits (f > v: f is not -infinity or NaN): the next float
    // down is one unit less in magnitude above zero, one more below, -denorm_min from +-0.
    std::uint32_t b = 0;
    std::memcpy(&b, &f, sizeof b);
    b = f > 0 ? b - 1 : f < 0 ? b + 1 : 0x80000001u;
    std::memcpy(&f, &b, sizeof f);
  }
  return f;
}

// The margins' test and setting at one rotation step.
struct MarginTest {
  // The oldest a margin may be (rotation steps) before its flight bound excludes nothing.
  static constexpr double kLifeSteps = 2147483648.0;  // 2^31

  double pitch_m;         // the periodic box along z (m)
  double eps_m;           // allowance for rounding (m)
  double flight_speed_m;  // h |omega dt|: the flight's largest displacement a rotation step (m)
  std::uint32_t now;      // the rotation step (low 32 bits)

  // Rotation steps since g was set: exact while fewer than 2^32 (modulo 2^32 across the wrap).
  std::uint32_t steps_since(const WallMargin& g) const { return now - g.stamp; }

  // Whether margin g excludes every wall contact of a sphere of radius R (m) centred at x (m).
  bool excludes_walls(const WallMargin& g, const double* x, double R) const {
    const double p = pitch_m, halfp = 0.5 * p;
    const double ex = x[0] - g.x, ey = x[1] - g.y;
    double ez = x[2] - g.z;
    if (ez > halfp) ez -= p;
    if (ez < -halfp) ez += p;
    const double n = static_cast<double>(steps_since(g));
    // |x - x_ref| < min(cyl, flight - h |omega dt| n) - R - eps, squared (no square root).
    const double room =
        std::min(static_cast<double>(g.cyl), g.flight - flight_speed_m * n) - (R + eps_m);
    return room > 0 && ex * ex + ey * ey + ez * ez < room * room;
  }

  // The same test wall by wall: whether g excludes a contact with the cylinders (barrel, shaft)
  // and with the flight; both hold exactly when excludes_walls() does. e2 is |x - x_ref|^2 and
  // flight_now g's flight bound less the flight's travel since it was set (m), so that
  // flight_now - |x - x_ref| is a lower bound on the flight's distance from x now.
  struct Exclusion {
    bool cyl, flight;
    double e2, flight_now;
  };
  Exclusion exclusion(const WallMargin& g, const double* x, double R) const {
    const double p = pitch_m, halfp = 0.5 * p;
    const double ex = x[0] - g.x, ey = x[1] - g.y;
    double ez = x[2] - g.z;
    if (ez > halfp) ez -= p;
    if (ez < -halfp) ez += p;
    const double e2 = ex * ex + ey * ey + ez * ez;
    const double n = static_cast<double>(steps_since(g));
    const double flight_now = g.flight - flight_speed_m * n;
    const double room_c = static_cast<double>(g.cyl) - (R + eps_m);
    const double room_f = flight_now - (R + eps_m);
    return {room_c > 0 && e2<room_c * room_c, room_f> 0 && e2 < room_f * room_f, e2, flight_now};
  }

  // New margins at centre x (m) from lower bounds on its distances to the cylinders and to the
  // flight (m, infinite for an absent wall), less the distance from x to the single-precision
  // reference point; the flight's at most h |omega dt| 2^31 (see above); stamped now.
  void set(WallMargin& g, const double* x, double cyl_lb, double flight_lb) const {
    g.x = static_cast<float>(x[0]);
    g.y = static_cast<float>(x[1]);
    g.z = static_cast<float>(x[2]);
    const double ex = x[0] - g.x, ey = x[1] - g.y, ez = x[2] - g.z;
    const double off = std::sqrt(ex * ex + ey * ey + ez * ez);
    double flight = flight_lb - off;
    if (flight_speed_m > 0) flight = std::min(flight, flight_speed_m * kLifeSteps);
    g.cyl = float_below(cyl_lb - off);
    g.flight = float_below(flight);
    g.stamp = now;
  }
};

}  // namespace screwflow::dem
