#include "default_job.h"

namespace gyrocomp::server {

v1::JobSpec DefaultJobSpec() {
  v1::JobSpec job;
  v1::GyratoryScene* g = job.mutable_gyratory();

  // The letter's baseline case, stated explicitly so the spec reads as the
  // experiment: d = 2 mm (spread 0.2), 100 kPa, 0.25 deg, 100 cP, but at
  // 100 rpm, the top of the letter's range: the slow stage compacts per
  // gyration (about 2e-3 of phi in the first one here; an upright mold does
  // not compact at all), so the fastest speed shows it in the least time.
  g->set_mean_diameter_mm(2.0);
  g->set_pressure_kpa(100.0);
  g->set_speed_rpm(100.0);
  g->set_tilt_deg(0.25);
  g->set_viscosity_cp(100.0);

  v1::Material* m = g->mutable_material();
  m->set_name("stone");
  m->set_youngs_modulus(30e9);
  m->set_poisson_ratio(0.2);
  m->set_density(2650.0);
  m->set_friction(0.2);
  m->set_restitution(0.5);

  // The size and the cost, tuned to a few minutes on 2 cores (README states
  // them): 1000 spheres in a 10 d mold (the letter's 20 d mold would hold
  // them in a layer 3 d thick), stiffness softened 20x (E = 1.5 GPa as
  // simulated: an opt-in that the result reports as youngs_modulus and the
  // elastic correction accounts for; 100x softer trips the 5% overlap
  // guard at 100 kPa), 0.6 s of gyration (one gyration at 100 rpm). The
  // load comes on over the automatic ramp of 2 tau_i (0.66 ms).
  g->set_particle_count(1000);
  g->set_mold_diameter_mm(20.0);
  g->set_stiffness_scale(0.05);
  g->set_rayleigh_fraction(0.2);
  g->set_duration(0.6);
  // Log-spaced samples from 0.1 tau_i (10 a decade) through the loading,
  // whose knee lies at a few ms, then one every 5 ms: 155 samples that
  // show both stages on a log-time axis.
  g->set_samples_per_decade(10);
  g->set_sample_interval(0.005);
  g->set_seed(1);
  // Snapshots for the pictures and the viewers (docs/snapshots.md): the end
  // of the fill, the settling and the tilt, the start of loading, 0.1 s and
  // the end (about 80 kB each in the store).
  g->set_snapshot_stages(true);
  for (double t : {0.0, 0.1, 0.6}) g->add_snapshot_times(t);
  return job;
}

}  // namespace gyrocomp::server
