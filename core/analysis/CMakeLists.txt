# Analysis of compaction curves: law fits (Eigen's Levenberg-Marquardt) and
# the elastic-compaction correction. Pure functions over plain vectors.
find_package(Eigen3 REQUIRED NO_MODULE)
add_library(gyrocomp_analysis
  compaction_fits.cc
  elastic_compaction.cc
  compaction_analysis.cc
  creep_slope.cc
)
target_link_libraries(gyrocomp_analysis PUBLIC gyrocomp_core PRIVATE Eigen3::Eigen)
gyrocomp_warnings(gyrocomp_analysis)
