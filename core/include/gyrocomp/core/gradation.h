// A gradation (a sieve analysis: sieve openings and percent passing) as the
// size distribution of a gyratory fill, cut at a smallest simulated size.
//
// Within a sieve interval the percent passing is taken as linear in log d
// (the semi-log interpolation of a gradation chart): the mass retained
// between two sieves is spread uniformly in ln d. Mass fractions are volume
// fractions (one specific gravity for the whole aggregate). Spheres stand for
// the aggregate above the cut; the fines below it are not simulated but
// folded into the mastic, and their volume fraction is reported.
#pragma once

#include <vector>

#include "gyrocomp/core/random.h"

namespace gyrocomp::core {

struct Sieve {
  double size = 0.0;             // opening, m
  double percent_passing = 0.0;  // % of the aggregate's mass (= volume) finer than `size`
};

struct Gradation {
  // Largest opening first, strictly decreasing; percent passing not
  // increasing down the list; the first sieve passes 100%.
  std::vector<Sieve> sieves;
  double cut = 0.0;  // smallest simulated diameter, m (>= the smallest sieve, < the largest)
};

// Diameters in [lower, upper], a share of the simulated aggregate.
struct SizeClass {
  double lower = 0.0;            // m
  double upper = 0.0;            // m
  double volume_fraction = 0.0;  // of the simulated (coarse) volume
  double number_fraction = 0.0;  // of the simulated spheres
};

// What a (validated) gradation puts in the mold.
struct SizeDistribution {
  std::vector<SizeClass> classes;  // largest first; intervals that retain nothing are left out
  double fines_fraction = 0.0;     // volume share of the whole aggregate below the cut
  double min_diameter = 0.0;       // the cut, m
  double max_diameter = 0.0;       // the top size (the smallest sieve passing 100%), m
  double mean_volume = 0.0;        // number mean of a sphere's volume, m^3
  double sauter_diameter = 0.0;    // d32 = E[d^3] / E[d^2], m: the fill's length scale d
};

// Percent passing at `size`, linear in log d between the neighbouring sieves
// (100 above the largest sieve; the smallest sieve's value below it).
double PercentPassing(const Gradation& g, double size);

// The simulated distribution of a gradation that ValidateGradation accepts.
SizeDistribution SimulatedSizes(const Gradation& g);

// One diameter of the distribution, from two draws of `rng`: the class by
// its number fraction, then d within it (number density ~ d^-4, so that the
// volume is uniform in ln d).
double DrawDiameter(const SizeDistribution& sizes, Random& rng);

}  // namespace gyrocomp::core
