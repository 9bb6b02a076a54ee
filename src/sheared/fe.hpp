#pragma once
// Taylor-Hood Q2-Q1 discretisation of the (r, zeta) channel cross-section, scaled by r_b: the
// mesh, the degrees of freedom, the assembled residual and its exact Jacobian.

#include <Eigen/Sparse>
#include <vector>

#include "kernels.hpp"
#include "screwflow/sheared/sheared.hpp"

namespace screwflow::sheared::detail {

enum class Side { shaft, barrel, leading, trailing };

struct WallSpec {
  double friction = 0.0;
  bool no_slip = false;
  // The wall-layer law: empty, Coulomb at friction; else mu_w = smooth_min(friction, f(K)),
  // K = sigma_ss / sigma_nn at the wall point (wall_friction in fe.cpp).
  SlipLimitCurve lateral;
  // Or f(E), E = (s_hat.D.s_hat) d_p / |s| the in-plane strain rate along the slip over the slip (not both).
  SlipLimitCurve rate;
};

struct Mesh {
  int nr = 0, nz = 0;                    // elements along r and zeta
  std::vector<double> re, ze;            // element edges (nr + 1, nz + 1)
  int vr() const { return 2 * nr + 1; }  // velocity nodes along r
  int vz() const { return 2 * nz + 1; }
  int pr() const { return nr + 1; }  // pressure nodes along r
  int pz() const { return nz + 1; }
  double node_r(int i) const;  // velocity node coordinates
  double node_z(int j) const;
};

// Edges of n cells on [a, b], clustered at both ends: x(s) = s - beta sin(2 pi s) / (2 pi) with
// (1 + beta) / (1 - beta) = grading, the ratio of the middle cell size to the wall cell size.
std::vector<double> graded_edges(double a, double b, int n, double grading);

class Problem {
 public:
  // fluidity: carry the nonlocal fluidity g as a fourth Q2 component of every velocity node.
  Problem(Mesh mesh, double lead, const WallSpec walls[4], double lz, bool fluidity = false);

  int size() const { return n_; }
  int components() const { return nc_; }  // per velocity node: 3, or 4 with the fluidity
  // Dofs are numbered node by node, r fastest, each vertex's pressure after its velocity, so that
  // the matrix is banded (bandwidth about 7 r-rows of dofs).
  // comp 0, 1, 2: u_r, W, u_n; 3: the fluidity g (nonlocal only).
  int velocity_dof(int i, int j, int comp) const { return vdof_[j * mesh_.vr() + i] + comp; }
  int pressure_dof(int i, int j) const { return pdof_[j * mesh_.pr() + i]; }
  bool is_pressure(int dof) const { return is_p_[dof] != 0; }
  bool is_fluidity(int dof) const { return is_g_[dof] != 0; }
  // The continuity rows sum to zero identically (no flux through any wall, and the quadrature
  // integrates the divergence exactly), so one of them, this one, carries the normalisation
  // g = (1 / L_zeta) int_barrel P_n dzeta - 1 instead.
  int normalisation_row() const { return pdof_[0]; }
  const Mesh& mesh() const { return mesh_; }
  double lead() const { return h_; }
  double lz() const { return lz_; }

  // Fixed values (no penetration, no-slip walls) written into x; true for fixed dofs.
  void apply_dirichlet(std::vector<double>& x) const;
  const std::vector<char>& fixed() const { return fixed_; }

  // F(x) and, when jac != nullptr, its Jacobian (the same sparsity pattern at every call).
  void assemble(const std::vector<double>& x, const Law& law, std::vector<double>& f,
                Eigen::SparseMatrix<double>* jac) const;
  // With dual numbers of N derivatives (N = 0: the residual alone, the same values).
  template <int N>
  void assemble_with(const std::vector<double>& x, const Law& law, std::vector<double>& f,
                     Eigen::SparseMatrix<double>* jac) const;

  // The local unknowns q at reference point (xi, eta) of element (er, ez), and the radius there.
  void evaluate(const std::vector<double>& x, int er, int ez, double xi, double eta, double q[kQ],
                double& r) const;

  struct WallTerms {
    double torque = 0.0;        // int_barrel mu P_n s_theta dzeta (scaled, per unit r_b^2 dtheta)
    double barrel_power = 0.0;  // int_barrel mu P_n s . (0, r, -h) dA
    double screw_power = 0.0;   // the same on shaft and flights
    double mean_barrel_pn = 0.0;
    // Per wall (index Side): int |F| dA and int P_n+ dA, whose ratio is the mobilised friction
    // (as the DEM measures it: total wall shear over total wall normal force).
    double shear[4] = {0.0, 0.0, 0.0, 0.0};
    double normal[4] = {0.0, 0.0, 0.0, 0.0};
    double area[4] = {0.0, 0.0, 0.0, 0.0};
    // int K P_n+ dA and int K_perp P_n+ dA (over normal[] the normal-force weighted means).
    double k[4] = {0.0, 0.0, 0.0, 0.0};
    double k_perp[4] = {0.0, 0.0, 0.0, 0.0};
    double e[4] = {0.0, 0.0, 0.0, 0.0};  // int E P_n+ dA
    // int t_z dA, t the friction traction on the material (-mu P_n s_hat): its axial component.
    double axial[4] = {0.0, 0.0, 0.0, 0.0};
    // Every quadrature point, scaled (lengths r_b, area r_b^2 per radian).
    std::vector<Result::WallPoint> points;
  };
  WallTerms wall_terms(const std::vector<double>& x, const Law& law) const;

 private:
  Mesh mesh_;
  double h_ = 0.0, lz_ = 0.0;
  WallSpec walls_[4];
  int nc_ = 3, nl_ = 31;
  int nv_ = 0, np_ = 0, n_ = 0;
  std::vector<int> vdof_, pdof_;
  std::vector<char> is_p_, is_g_;
  std::vector<char> fixed_;
  std::vector<double> fixed_value_;
  // The Jacobian's sparsity pattern (compressed, values zero) and where each entry lands in its
  // values: slot_[(element * nl + local row) * nl + local column] (-1 for a row not assembled
  // there: fixed or the normalisation row), diagonal_slot_[dof] for a fixed dof's unit row,
  // norm_slot_[dof] for the normalisation row's entry in column dof (-1 where it has none).
  Eigen::SparseMatrix<double> pattern_;
  std::vector<int> slot_, diagonal_slot_, norm_slot_;
  void build_pattern();
  // Whether the element loop assembles row dof: not a fixed dof's unit row, not the normalisation.
  bool assembled_row(int dof) const { return !fixed_[dof] && dof != normalisation_row(); }
};

}  // namespace screwflow::sheared::detail
