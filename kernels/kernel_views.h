// Plain views of the columns the kernels read and write. The kernels own nothing; an embedding
// code can point these at its own arrays.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mpstopo::kernels {

// The kinematics of the bond model (docs/MODEL.md section 2): finite rotations or linearised.
enum class Kinematics { finite, small };

// The state the integrators advance, and their constants (kernels/integrate_kernel.h, and
// kernels/integrate_kernel_3d.h on the cubic lattice).
template <class Real>
struct IntegrateView {
  Real *ux, *uy, *theta, *vx, *vy, *omega;
  const Real *fx, *fy, *torque, *load_x, *load_y;
  const std::uint8_t* flags;  // bit 0, 1, 2: x, y, rotation fixed
};

template <class Real>
struct IntegrateConstants {
  Real dt;
  Real inv_mass, inv_inertia;
  Real load_scale;  // multiplies the external load
  Real damping;     // c, 1/s
};

template <class Real>
struct IntegrateView3 {
  Real *ux, *uy, *uz, *tx, *ty, *tz, *vx, *vy, *vz, *wx, *wy, *wz, *qw, *qx, *qy, *qz;
  const Real *fx, *fy, *fz, *mx, *my, *mz, *load_x, *load_y, *load_z;
  const std::uint8_t* flags;  // bit d: unknown d fixed (0-2 displacement, 3-5 rotation)
};

// Constants of one stencil direction (slot). Every particle's bond in slot k has the same
// reference vector r0, so everything that depends on r0 alone is computed once per slot.
template <class Real>
struct SlotConstants {
  Real r0x, r0y;       // reference bond vector r0_ij, m
  Real inv_len0;       // 1 / |r0|
  Real len0_2;         // |r0|^2
  Real inv_len0_2;     // 1 / |r0|^2
  Real strain_weight;  // lambda (d / n0) w: sig_m per unit bond normal strain (u . e) / |r0|, (7)
  Real dev_stiffness;  // K_dev = 4 mu d V w / (n0 |r0|^2), (10) times m
  Real hydro_weight;   // H = d V w / n0, (11) times m
  Real bond_stress;    // 2 mu / |r0|: bond stress per unit stretch, (6)
  Real vm_weight;      // (d / n0) w: the average of (19)
  Real r0z = 0;        // z component of r0 on the cubic lattice; 0 in 2D
};

// Slot-major bond table (ELLPACK): the neighbour of particle i in slot k is
// neighbour[k * stride + i]. A missing bond points at i itself and has pair_factor 0, so a
// kernel can stream every slot of every particle without branches.
template <class Real>
struct BondView {
  std::size_t stride = 0;
  int slots = 0;
  const std::int32_t* neighbour = nullptr;
  // g_ij of the surface correction; 0 = no bond. Single precision in every kernel: it is a
  // ratio of number densities, exact to far less than the model's own error.
  const float* pair_factor = nullptr;
  const SlotConstants<Real>* slot = nullptr;
  // For the SIMD kernels, optional: bit k of runs[b] is set when the neighbours in slot k of
  // batch b (particles [b W, (b + 1) W), W the lane count) are one contiguous run of present
  // bonds, so that a plain load replaces a gather; bit k of unit[b] when, besides, every pair
  // factor of the slot is exactly 1 (the bulk), so that neither the neighbours nor the factors
  // need loading: the run starts at particle run_start[b * slots + k]. Null, or found for another
  // lane count than the kernel's (run_lanes): the kernels test each batch and load everything.
  const std::uint32_t* runs = nullptr;
  const std::uint32_t* unit = nullptr;
  const std::int32_t* run_start = nullptr;
  std::size_t run_lanes = 0;
  // Optional as well: bit k of partial[b] is set when slot k of batch b has missing bonds and its
  // present ones are lanes of a contiguous run from run_start[b * slots + k] (that run inside the
  // particles): a row's end, or a surface. The kernels then load the run and give the missing
  // lanes their own particle's values, which is what a gather through the missing bonds' own
  // indices reads, so the results are the same to the bit.
  const std::uint32_t* partial = nullptr;
};

// Particle state the force passes read.
template <class Real>
struct StateView {
  const Real* ux = nullptr;
  const Real* uy = nullptr;
  const Real* theta = nullptr;
  const Real* half_sin = nullptr;   // sin(theta / 2), finite kinematics only
  const Real* half_vers = nullptr;  // 1 - cos(theta / 2), finite kinematics only
};

// Particle state the 3D force passes read.
template <class Real>
struct StateView3 {
  const Real* ux = nullptr;
  const Real* uy = nullptr;
  const Real* uz = nullptr;
  const Real* tx = nullptr;  // rotation vector, small kinematics
  const Real* ty = nullptr;
  const Real* tz = nullptr;
  const Real* qw = nullptr;  // unit quaternion of the rotation, finite kinematics
  const Real* qx = nullptr;
  const Real* qy = nullptr;
  const Real* qz = nullptr;
};

// What the two 3D passes write.
template <class Real>
struct ForceView3 {
  Real* sigma_m = nullptr;
  Real* fx = nullptr;
  Real* fy = nullptr;
  Real* fz = nullptr;
  Real* tx = nullptr;  // torque
  Real* ty = nullptr;
  Real* tz = nullptr;
};

// What the two passes write.
template <class Real>
struct ForceView {
  Real* sigma_m = nullptr;  // hydrostatic stress, pass 1
  Real* fx = nullptr;       // internal force, pass 2
  Real* fy = nullptr;
  Real* torque = nullptr;
};

}  // namespace mpstopo::kernels
