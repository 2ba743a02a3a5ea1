// Strict loader of gain files (docs/design.md section 6) written by tools/lpv_synth.py.
//
// A gain file holds the LPV schedule K(p) = K0 + p K1 on p in [p_min, p_max] (paper section 3),
// the D-region it was designed for (eqs. 17-19), the omega_r robustness range, and optionally the
// LMI certificate (W, Y0, Y1), the tool's verification figures, solver and timing. The layout
// and its rules are documented in tools/lpv_tracker_tools/gain_file.py; this loader accepts
// exactly that: every required key present, no unknown key at any level, 2x3 / 3x3 shapes,
// finite numbers, p_min <= p_max, a valid region (null = constraint not imposed).
//
// At load the gain is re-verified with the core's verify_region() over the file's region,
// [p_min, p_max] and omega range, plus closed-loop stability (max Re < 0, which a disk alone
// does not imply), and, when the file has a certificate, the certificate's own LMIs at every
// (p, omega_r) vertex. A gain that fails is refused (GainVerificationError) unless
// GainLoadOptions::allow_unverified is set.
//
// The optional `slope` section makes the schedule slope-aware (docs/design.md section 3.10):
// K = K0 + v_r0 K1 + cos(theta) K2, re-verified with verify_slope_region() on the inclined-plane
// model over |theta| <= theta_max_deg, and its certificate (with Y2 = K2 W) checked at every
// (v_r0, omega_r, slope) vertex. K2's (and Y2's) v row must be zero: only omega is scheduled
// on cos(theta), which keeps the LMIs affine.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "lpv_tracker/gain_schedule.hpp"
#include "lpv_tracker/io/config_error.hpp"
#include "lpv_tracker/region_verifier.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace io {

/// A well-formed gain file whose gain fails the re-verification at load. key() is "region"
/// (or "certificate" for a certificate that does not satisfy its LMIs).
class GainVerificationError : public ConfigError {
 public:
  using ConfigError::ConfigError;
};

/// LMI certificate: W = W^T > 0 with K0 = Y0 W^-1, K1 = Y1 W^-1 (paper section 3).
struct GainCertificate {
  Matrix3<double> W = Matrix3<double>::Identity();
  Matrix23<double> Y0 = Matrix23<double>::Zero();
  Matrix23<double> Y1 = Matrix23<double>::Zero();
  Matrix23<double> Y2 = Matrix23<double>::Zero();  ///< slope-aware files: K2 = Y2 W^-1
};

/// The `slope` section of a slope-aware gain file.
struct SlopeSection {
  double theta_max_deg = 0;                        ///< slope range |theta| <= this, (0, 90) [deg]
  OmegaCommand omega_command = OmegaCommand::body_rate;  ///< model of the omega command
  int n_theta = 61;                                ///< theta values of the re-verification [-]
};

/// The figures tools/lpv_synth.py wrote into the file (`verification:`), same definitions as
/// RegionReport.
struct RecordedVerification {
  int n_p = 1;                                     ///< grid values of p [-]
  int n_omega = 1;                                 ///< grid values of omega_r [-]
  double worst_real_part = 0;                      ///< max Re(lambda) [1/s]
  double worst_modulus = 0;                        ///< max |lambda| [1/s]
  double worst_angle_deg = 0;                      ///< max atan2(|Im|, -Re) [deg]
  std::optional<double> ts;                        ///< ZOH control period of the discrete check [s]
  std::optional<double> discrete_spectral_radius;  ///< [-], with ts
};

struct GainLoadOptions {
  /// Accept a gain that fails the re-verification (GainFile::verified() tells).
  bool allow_unverified = false;
  /// Grid values of p for the re-verification; 0 = the file's verification.n_p, else 101.
  int n_p = 0;
  /// Grid values of omega_r; 0 = the file's verification.n_omega, else 21 (1 for a point range).
  int n_omega = 0;

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// A loaded gain file.
struct GainFile {
  std::string path;               ///< as given to the loader
  std::string source;             ///< e.g. "lpv_synth", "published"; empty when absent
  GainSchedule<double> schedule;  ///< p_min, p_max [m/s], K0, K1 [per m/s]
  DRegion<double> region;         ///< the file's D-region
  double omega_r_min = 0;         ///< robustness range [rad/s]
  double omega_r_max = 0;         ///< [rad/s]
  std::string objective;          ///< design.objective; empty when absent
  std::string solver_name;        ///< solver.name; empty when absent
  std::string solver_version;     ///< solver.version; empty when absent
  std::optional<GainCertificate> certificate;
  std::optional<RecordedVerification> recorded;  ///< the tool's figures
  std::optional<SlopeSection> slope;             ///< set for a slope-aware schedule
  VerificationGrid<double> grid;                 ///< grid of the load-time re-verification
  RegionReport<double> report;                   ///< the load-time re-verification
  bool stable = false;                           ///< report.max_real < 0
  /// Largest eigenvalue over the certificate's LMIs (< 0 when it holds); empty without one.
  std::optional<double> certificate_max_eig;

  /// Region met on the grid, loop stable, and the certificate (if any) holds.
  bool verified() const noexcept {
    return report.ok() && stable && (!certificate_max_eig || *certificate_max_eig < 0.0);
  }
};

/// Reads and validates a gain file. Throws ConfigError ("FILE: KEY: reason") for an unreadable
/// or malformed file and GainVerificationError for a gain that fails re-verification (unless
/// options.allow_unverified).
GainFile load_gain_file(const std::string& path, const GainLoadOptions& options = {});

/// As load_gain_file, from YAML text; `name` stands for the file in messages.
GainFile parse_gain_file(const std::string& yaml_text, const std::string& name,
                         const GainLoadOptions& options = {});

/// Largest eigenvalue over the D-region LMIs of eqs. (16)-(19) for certificate c at every
/// vertex of [p_min, p_max] x [omega_r_min, omega_r_max], and -lambda_min(W). Negative when the
/// certificate proves the region for the whole box.
double certificate_max_eigenvalue(const GainCertificate& c, const DRegion<double>& region,
                                  double p_min, double p_max, double omega_r_min,
                                  double omega_r_max);

/// The same for a slope-aware certificate (W, Y0, Y1, Y2) on the inclined-plane model: the LMIs
/// at every (v_r0, omega_r, (cos, 1/cos)-polytope) vertex of tools/lpv_tracker_tools/
/// slope_synthesis.py. Negative when it proves the region on every slope |theta| <= theta_max;
/// +infinity when Y2's v row is not zero (the LMIs are then quadratic in cos(theta), which no
/// vertex check proves; the loader refuses such a K2 / Y2).
double slope_certificate_max_eigenvalue(const GainCertificate& c, const DRegion<double>& region,
                                        double p_min, double p_max, double omega_r_min,
                                        double omega_r_max, const SlopeSection& slope);

}  // namespace io
}  // namespace lpv_tracker
