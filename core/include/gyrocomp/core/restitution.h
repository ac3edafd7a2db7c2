// Calibration of the Hertz damping for a target coefficient of restitution.
//
// With F_n = k_n d^(3/2) + c_n d^(1/4) d' and c_n = 2 sqrt(5/6) b sqrt(2 E* sqrt(R*) m*),
// a head-on impact in units of the impact speed and the Hertz length obeys
//   x'' = -max(0, x^(3/2) + sqrt(5) b x^(1/4) x'),  x(0) = 0, x'(0) = 1,
// so the restitution depends on b alone, not on the speed, size or stiffness.
// The Tsuji relation b = -ln e / sqrt(ln^2 e + pi^2) assumes the force may turn
// attractive; with the no-attraction clamp it overestimates e. We invert the
// clamped law numerically instead (docs/physics.md section 2).
#pragma once

namespace gyrocomp::core {

// The Tsuji damping factor b(e) = -ln e / sqrt(ln^2 e + pi^2), >= 0.
double TsujiDampingFactor(double restitution);

// Restitution of the clamped law for damping factor b (integrates the ODE).
double ClampedHertzRestitution(double damping_factor);

// The damping factor b >= 0 whose clamped impact rebounds with restitution e,
// for e in (0, 1]; e = 1 gives 0. Accurate to about 1e-6 in e.
double DampingFactorForRestitution(double restitution);

}  // namespace gyrocomp::core
