// Which contact models a scene runs: one line per model.
#include "contact/contact_model.h"
#include "contact/rolling_resistance.h"

namespace gyrocomp::core {

std::vector<std::unique_ptr<ContactModel>> MakeContactModels(const std::vector<Material>& materials,
                                                             const std::vector<Wall>& walls) {
  std::vector<std::unique_ptr<ContactModel>> models;
  if (RollingResistanceModel::WantedBy(materials)) {
    models.push_back(std::make_unique<RollingResistanceModel>(materials, walls));
  }
  return models;
}

}  // namespace gyrocomp::core
