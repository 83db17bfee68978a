// A design kept mirror-symmetric about the domain's mid-lines: the rule's stresses are averaged
// over each cell's mirror images, and its changes closed under the mirrors (a cell removed or born
// takes its images with it), so that a symmetric design stays symmetric under any loads.
#pragma once

#include <vector>

#include "engine/model/body.h"
#include "engine/optimize/ca_eso_rule.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/optimize_settings.h"

namespace mpstopo {

class DesignSymmetry {
 public:
  DesignSymmetry() = default;
  // Mid-lines of the domain's cells (supports included: the ground is part of the picture).
  DesignSymmetry(Symmetry symmetry, const DesignDomain& domain);

  bool active() const { return symmetry_ != Symmetry::none; }
  // The other cells of (i, j, k)'s orbit: one image for each mirror, three for two mirrors, seven
  // for three (fewer where images coincide); on the cubic lattice the mirrors are mid-planes.
  std::vector<LatticeCell> images(int i, int j, int k = 0) const;
  std::vector<LatticeCell> images(const LatticeCell& c) const { return images(c.i, c.j, c.k); }

  // Each particle's stress replaced by the mean over the particles of its orbit. B: a Body of either lattice.
  template <class B>
  void average(const B& body, std::vector<double>& stress) const;

  // The changes closed under the mirrors: a design particle is removed if a design image of it
  // is removed, or is missing and not born (unless `kept` holds it: then the image is born); a
  // cell is born if any cell of its orbit is (and it is an empty design cell). Births keep their
  // order, each followed by its images. Protected cells (supports, loads, frozen) are never
  // changed and do not change their images.
  template <class B>
  void close(const B& body, const DesignDomain& domain, StageChanges& changes,
             const std::vector<bool>* kept = nullptr) const;

  // The domain's cells with a mirror image outside the domain: where the domain itself is not
  // symmetric (such cells are decided with the images they have). Supports, loads and frozen
  // cells whose images are design cells are not counted: an asymmetric load is what symmetry is for.
  std::size_t unmatched_cells() const { return unmatched_; }

 private:
  Symmetry symmetry_ = Symmetry::none;
  long long mirror_i_ = 0, mirror_j_ = 0, mirror_k_ = 0;  // i -> mirror_i_ - i, and so on
  std::size_t unmatched_ = 0;
};

}  // namespace mpstopo
