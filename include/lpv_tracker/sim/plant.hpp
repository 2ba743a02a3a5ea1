// The simulated robot: an ODE rigid-body differential-drive robot (chassis box, two driven
// sphere wheels on hinge joints with velocity motors and a torque limit, a frictionless ball
// caster on the chassis) on a Terrain, with gravity and Coulomb friction (friction pyramid,
// its normal force per PlantConfig::friction_normal, first friction direction along the
// wheel's rolling direction).
// No ODE header here: the implementation hides behind a pimpl (src/sim/plant.cpp).
//
// Conventions (docs/design.md section 2): world ENU, body FLU, base_link on the ground under
// the axle midpoint; pitch theta > 0 nose up (climbing), i.e. theta = asin(x_body . z_world).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "lpv_tracker/sim/robot_params.hpp"
#include "lpv_tracker/sim/terrain.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace sim {

struct PlantConfig {
  double physics_dt = 0.001;                    ///< ODE step [s]
  Eigen::Vector3d gravity = {0.0, 0.0, -9.81};  ///< world [m/s^2]
  /// exact: dWorldStep (Dantzig LCP) solves the ~20 constraint rows of this robot exactly, as
  /// fast as QuickStep with 20 iterations (4-8 us per step measured), and a robot holding on
  /// a 30 deg ramp does not creep (QuickStep-20 creeps ~1.4 mm/s, QuickStep-50 ~0.1 mm/s).
  /// quickstep: dWorldQuickStep with solver_iterations (iterative, O(rows)).
  enum class Solver { exact, quickstep };
  Solver solver = Solver::exact;
  int solver_iterations = 20;          ///< QuickStep iterations (quickstep only)
  int max_chassis_contacts = 4;        ///< contact points per chassis-box pair
  /// The normal force N of each contact's friction bound |f1|, |f2| <= mu N (the pyramid).
  /// lcp: ODE's dContactApprox1, the normal force the Dantzig LCP holds when it adds the friction
  /// rows, before the friction's own load transfer (a wheel sliding under the push carries up
  /// to 13 % more friction than mu N at 1 ms); converges in physics_dt only below ~0.25 ms.
  /// contact_law: the contact's spring-damper law at the start of the step,
  /// N = max(0, kp depth - kd v_sep) (robot contact_stiffness, contact_damping; v_sep the
  /// separating speed along the normal [m/s]): first-order convergent under the push, but where
  /// a wheel rolls over a convex edge the damper reads the step's normal rotation as separation
  /// (the -30 deg crease at 2 ms: the wheels slide onto the descent).
  /// previous_step: the normal force the previous step's LCP solution gave the same contact
  /// (same robot part, same terrain geom; a new contact takes contact_law's N): the contact
  /// law's value on flat ground, so first-order convergent under the push, and the constraint's
  /// own force at an edge; converged at 2 ms to within 0.5 % on paper_ramps in every phase.
  /// The default. docs/experiments.md, "The friction bound and physics_dt".
  enum class FrictionNormal { lcp, contact_law, previous_step };
  FrictionNormal friction_normal = FrictionNormal::previous_step;
  /// previous_step only: when a contact's solved normal force differs from the bound's N by
  /// more than kFrictionBoundTolerance (5 % of the solved force, and 0.5 N), the step is solved
  /// again from the same state with the solved forces as the bounds, up to this many times
  /// (0: never, the default). Through an impact N changes by a quarter per 1 ms step, so the
  /// last step's N is the wrong bound there: with 5 re-solves the sliding impact of
  /// faults/low_friction_ramp (nonlinear) converges at 2 ms (docs/experiments.md, "The friction
  /// bound and physics_dt").
  int friction_iterations = 0;
  static constexpr double kFrictionBoundTolerance = 0.05;
  static constexpr int kMaxFrictionIterations = 20;
  double blowup_speed = 50.0;          ///< any body faster than this is a blow-up [m/s]
  double blowup_angular_rate = 500.0;  ///< ... or spinning faster than this [rad/s]

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    auto bad = [](const std::string& field, const std::string& why) {
      throw std::invalid_argument("PlantConfig." + field + ": " + why);
    };
    if (!std::isfinite(physics_dt) || physics_dt <= 0.0 || physics_dt > 0.05)
      bad("physics_dt", "must be finite, > 0 and <= 0.05 [s]");
    if (!gravity.allFinite()) bad("gravity", "must be finite [m/s^2]");
    if (solver_iterations < 1 || solver_iterations > 1000)
      bad("solver_iterations", "must be in [1, 1000]");
    if (max_chassis_contacts < 1 || max_chassis_contacts > 16)
      bad("max_chassis_contacts", "must be in [1, 16]");
    if (friction_iterations < 0 || friction_iterations > kMaxFrictionIterations)
      bad("friction_iterations", "must be in [0, 20]");
    if (!std::isfinite(blowup_speed) || blowup_speed <= 0.0)
      bad("blowup_speed", "must be finite and > 0 [m/s]");
    if (!std::isfinite(blowup_angular_rate) || blowup_angular_rate <= 0.0)
      bad("blowup_angular_rate", "must be finite and > 0 [rad/s]");
  }
};

/// The names of PlantConfig::FrictionNormal in scenario files, lpv_sim and metrics.json.
inline const char* to_string(PlantConfig::FrictionNormal f) noexcept {
  switch (f) {
    case PlantConfig::FrictionNormal::contact_law:
      return "contact_law";
    case PlantConfig::FrictionNormal::previous_step:
      return "previous_step";
    case PlantConfig::FrictionNormal::lcp:
      break;
  }
  return "lcp";
}

/// The FrictionNormal named `name` (to_string's names); false if none is.
inline bool parse_friction_normal(const std::string& name, PlantConfig::FrictionNormal& out) {
  for (const auto f : {PlantConfig::FrictionNormal::lcp, PlantConfig::FrictionNormal::contact_law,
                       PlantConfig::FrictionNormal::previous_step})
    if (name == to_string(f)) {
      out = f;
      return true;
    }
  return false;
}

struct WheelState {
  double angle = 0.0;   ///< accumulated (unwrapped) hinge angle, + = forward [rad]
  double speed = 0.0;   ///< hinge rate relative to the chassis, + = forward [rad/s]
  double target = 0.0;  ///< speed target last set (clamped to wheel_max_speed) [rad/s]
  double setpoint =
      0.0;              ///< motor setpoint, slewed towards target (wheel_max_acceleration) [rad/s]
  double torque = 0.0;  ///< motor torque on the wheel about its axle in the last step [N m]
  bool in_contact = false;  ///< touched the terrain in the last physics step
};

/// Ground truth after the last physics step.
struct PlantState {
  double time = 0.0;                                                ///< [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               ///< base_link origin, world [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< body -> world
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();           ///< body -> world
  double yaw = 0.0;    ///< psi = atan2(x_b.y, x_b.x) [rad]
  double pitch = 0.0;  ///< theta = asin(x_b.z), + = nose up / climbing [rad]
  double roll = 0.0;   ///< phi = atan2(R(2,1), R(2,2)) (ZYX), + = left side up [rad]
  Eigen::Vector3d velocity_world = Eigen::Vector3d::Zero();          ///< of base_link [m/s]
  Eigen::Vector3d velocity_body = Eigen::Vector3d::Zero();           ///< of base_link, FLU [m/s]
  Eigen::Vector3d angular_velocity_world = Eigen::Vector3d::Zero();  ///< [rad/s]
  Eigen::Vector3d angular_velocity_body =
      Eigen::Vector3d::Zero();  ///< FLU, what a gyro sees [rad/s]
  double ground_speed = 0.0;    ///< horizontal velocity along the heading (cos psi, sin psi) [m/s]
  Eigen::Vector3d com_position = Eigen::Vector3d::Zero();  ///< whole-robot CoM, world [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();  ///< whole-robot CoM velocity [m/s]
  WheelState left;
  WheelState right;
  bool caster_in_contact = false;   ///< the caster touched the terrain in the last physics step
  bool chassis_in_contact = false;  ///< the chassis box touched the terrain in the last step
  std::uint64_t chassis_contact_steps = 0;  ///< physics steps with chassis contact since start
  /// A disturbance acted in one of the physics steps of the last Plant::step() call, so far
  /// (an impulse acts in one physics step; a control period spans several)
  bool push_active = false;

  /// Planar pose (x, y, psi).
  Pose2<double> pose2() const noexcept { return {position.x(), position.y(), yaw}; }
};

/// A push on the chassis: a force [N] for `duration` [s], or an impulse [N s].
struct Disturbance {
  enum class Kind { force, impulse };
  enum class Frame { world, body };
  double time = 0.0;  ///< start [s] (schedule())
  Kind kind = Kind::force;
  Eigen::Vector3d vector = Eigen::Vector3d::Zero();  ///< force [N] or impulse [N s]
  double duration = 0.1;       ///< [s], force only (an impulse acts in one physics step)
  Frame frame = Frame::world;  ///< frame of `vector` (body: follows the robot)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< application point in base_link [m]

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    if (!std::isfinite(time) || time < 0.0)
      throw std::invalid_argument("Disturbance.time: must be finite and >= 0 [s]");
    if (!vector.allFinite()) throw std::invalid_argument("Disturbance.vector: must be finite");
    if (kind == Kind::force && (!std::isfinite(duration) || duration <= 0.0))
      throw std::invalid_argument("Disturbance.duration: must be finite and > 0 [s]");
    if (!point.allFinite()) throw std::invalid_argument("Disturbance.point: must be finite [m]");
  }
};

/// Raised when the physics produces a non-finite or absurd state; the plant is dead afterwards.
class PhysicsBlowUp : public std::runtime_error {
 public:
  explicit PhysicsBlowUp(const std::string& what) : std::runtime_error(what) {}
};

/// Called after every physics step with the states before and after it (e.g. the IMU model).
class PhysicsStepObserver {
 public:
  virtual ~PhysicsStepObserver() = default;
  virtual void on_physics_step(const PlantState& before, const PlantState& after,
                               double dt) noexcept = 0;
};

class Plant {
 public:
  /// Builds the world with the robot standing at `start` (x, y [m], psi [rad]) on the surface
  /// found there (its orientation follows the surface normal). `seed` seeds ODE's random
  /// constraint reordering (QuickStep), saved and restored around every step so plants in one
  /// thread do not disturb each other. ODE's generator is process-global: step plants of
  /// different threads one at a time.
  /// Throws std::invalid_argument for invalid parameters, std::runtime_error if ODE was built
  /// without double precision.
  Plant(const RobotParams& robot, const Terrain& terrain, const PlantConfig& config,
        const Pose2<double>& start, std::uint64_t seed);
  ~Plant();
  Plant(Plant&&) noexcept;
  Plant& operator=(Plant&&) noexcept;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  /// Motor speed targets [rad/s], + = forward; clamped to +-wheel_max_speed. The motor
  /// setpoint follows at most wheel_max_acceleration per second (updated every physics step).
  /// Throws std::invalid_argument if non-finite.
  void set_wheel_speed_targets(double left, double right);

  /// Advances by dt [s], a whole multiple of physics_dt (else std::invalid_argument), in
  /// physics_dt substeps; `observer` (optional) sees every substep. Throws PhysicsBlowUp.
  void step(double dt, PhysicsStepObserver* observer = nullptr);

  /// Queues a disturbance that starts at d.time (absolute plant time, >= time()).
  void schedule(const Disturbance& d);
  /// Starts a disturbance now (d.time is ignored).
  void apply(Disturbance d);

  const PlantState& state() const noexcept;
  double time() const noexcept;
  const RobotParams& robot() const noexcept;
  const PlantConfig& config() const noexcept;
  const TerrainMap& terrain() const noexcept;
  std::uint64_t physics_steps() const noexcept;
  /// Solves beyond each step's first, for the friction bounds (PlantConfig::friction_iterations;
  /// a step solved again twice counts 2).
  std::uint64_t friction_resolves() const noexcept;

  /// The terrain as ODE collides it: a vertical ray cast down from z = 100 m at (x, y) [m]
  /// against the ground plane, every strip box and the heightfield; the highest hit's height
  /// [m] and upward normal (friction and gradient filled from them, `patch` from the geom).
  /// Checks TerrainMap::surface_at() against the collision geometry.
  SurfacePoint collide_terrain_at(double x, double y) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sim
}  // namespace lpv_tracker
