#include "engine/optimize/design_symmetry.h"

#include <algorithm>
#include <set>

#include "engine/model/lattice_body.h"

namespace mpstopo {

DesignSymmetry::DesignSymmetry(Symmetry symmetry, const DesignDomain& domain)
    : symmetry_(symmetry),
      mirror_i_((long long)domain.imin() + domain.imax()),
      mirror_j_((long long)domain.jmin() + domain.jmax()),
      mirror_k_((long long)domain.kmin() + domain.kmax()) {
  if (!active()) return;
  for (int k = domain.kmin(); k <= domain.kmax(); ++k)
    for (int j = domain.jmin(); j <= domain.jmax(); ++j)
      for (int i = domain.imin(); i <= domain.imax(); ++i) {
        if (domain.role(i, j, k) == CellRole::outside) continue;
        for (const LatticeCell& m : images(i, j, k))
          if (domain.role(m) == CellRole::outside) {
            ++unmatched_;
            break;
          }
      }
}

std::vector<LatticeCell> DesignSymmetry::images(int i, int j, int k) const {
  std::vector<LatticeCell> out;
  const int mirrored = int(symmetry_);
  // Each non-empty set of the mirrored axes, in the order x, y, xy, z, xz, yz, xyz.
  for (int set = 1; set < 8; ++set) {
    if ((set & mirrored) != set) continue;
    const LatticeCell c{set & 1 ? int(mirror_i_ - i) : i, set & 2 ? int(mirror_j_ - j) : j,
                        set & 4 ? int(mirror_k_ - k) : k};
    if (!(c == LatticeCell{i, j, k}) && std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  }
  return out;
}

template <class B>
void DesignSymmetry::average(const B& body, std::vector<double>& stress) const {
  if (!active()) return;
  const std::vector<double> original = stress;
  for (std::size_t p = 0; p < body.size(); ++p) {
    double sum = original[p];
    int count = 1;
    for (const LatticeCell& m : images(cell_of(body, p))) {
      const std::int32_t q = find_cell(body, m);
      if (q >= 0) sum += original[std::size_t(q)], ++count;
    }
    stress[p] = sum / count;
  }
}

template <class B>
void DesignSymmetry::close(const B& body, const DesignDomain& domain, StageChanges& changes,
                           const std::vector<bool>* kept) const {
  if (!active()) return;
  const std::vector<bool> keep = changes.keep;
  const std::set<LatticeCell> born_cells(changes.born.begin(), changes.born.end());
  std::vector<LatticeCell> images_to_grow;
  for (std::size_t p = 0; p < body.size(); ++p) {
    if (!keep[p] || !domain.removable(cell_of(body, p))) continue;
    for (const LatticeCell& m : images(cell_of(body, p))) {
      if (!domain.removable(m)) continue;  // a protected image (load, frozen) or none
      const std::int32_t q = find_cell(body, m);
      if (q >= 0) {
        if (!keep[std::size_t(q)]) changes.keep[p] = false;  // goes with its removed image
      } else if (!born_cells.count(m)) {
        // The image is missing (an earlier stage's asymmetry): the particle goes too, unless the
        // load-path guard keeps it, and then its image grows.
        if (kept && (*kept)[p])
          images_to_grow.push_back(m);
        else
          changes.keep[p] = false;
      }
    }
  }
  changes.born.insert(changes.born.end(), images_to_grow.begin(), images_to_grow.end());
  std::vector<LatticeCell> born;
  std::set<LatticeCell> chosen;
  const auto add = [&](const LatticeCell& c) {
    if (domain.removable(c) && find_cell(body, c) < 0 && chosen.insert(c).second) born.push_back(c);
  };
  for (const LatticeCell& c : changes.born) {
    add(c);
    for (const LatticeCell& m : images(c)) add(m);
  }
  changes.born = std::move(born);
}

template void DesignSymmetry::average(const Body<float, 2>&, std::vector<double>&) const;
template void DesignSymmetry::average(const Body<double, 2>&, std::vector<double>&) const;
template void DesignSymmetry::close(const Body<float, 2>&, const DesignDomain&, StageChanges&,
                                    const std::vector<bool>*) const;
template void DesignSymmetry::close(const Body<double, 2>&, const DesignDomain&, StageChanges&,
                                    const std::vector<bool>*) const;

template void DesignSymmetry::average(const Body<float, 3>&, std::vector<double>&) const;
template void DesignSymmetry::average(const Body<double, 3>&, std::vector<double>&) const;
template void DesignSymmetry::close(const Body<float, 3>&, const DesignDomain&, StageChanges&,
                                    const std::vector<bool>*) const;
template void DesignSymmetry::close(const Body<double, 3>&, const DesignDomain&, StageChanges&,
                                    const std::vector<bool>*) const;

}  // namespace mpstopo
