// ODE implementation of lpv_tracker::sim::Plant (see plant.hpp).
//
// Bodies: chassis (box geom + caster sphere geom, body origin at the chassis CoM) and two
// wheels (sphere geoms, disc inertia) on hinges along body +y with velocity motors
// (dParamVel, dParamFMax = wheel_max_torque); the setpoint slews towards the target at
// wheel_max_acceleration (a motor driver's speed ramp). Terrain: plane z = 0 plus one static box
// per terrain section and the heightfield (dGeomHeightfieldDataBuildDouble, placeable, its local
// y turned to world z; ground contacts under its footprint are dropped; the wheel and caster
// spheres meet it through the exact heightfield_contact.hpp, not ODE's sphere collider, which
// misses contacts beside grid lines). Only robot-vs-terrain
// pairs are collided (dSpaceCollide2). Contacts: friction pyramid |f1|, |f2| <= mu N with
// mu = min(robot part, surface) and N per PlantConfig::friction_normal (lcp: dContactApprox1;
// contact_law: a fixed bound mu N from the contact law at the start of the step;
// previous_step: a fixed bound mu N from the contact's LCP force of the last step); wheels set
// the first friction direction to their rolling direction; compliance from stiffness kp /
// damping kd:
//   ERP = h kp / (h kp + kd),  CFM = 1 / (h kp + kd)   (ODE manual, "soft contact").
#include "lpv_tracker/sim/plant.hpp"

#include <ode/ode.h>
#include <ode/threading_impl.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>
#include <utility>

#include "lpv_tracker/sim/heightfield_contact.hpp"

namespace lpv_tracker {
namespace sim {
namespace {

static_assert(sizeof(dReal) == sizeof(double),
              "lpv_tracker needs ODE in double precision (dDOUBLE)");

void init_ode() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  dAllocateODEDataForThread(dAllocateMaskAll);
  if (!dCheckConfiguration("ODE_double_precision"))
    throw std::runtime_error("lpv_tracker_sim: libode was built without double precision");
}

enum class GeomKind { wheel_left, wheel_right, caster, chassis, ground, patch, heightfield };

struct GeomInfo {
  GeomKind kind = GeomKind::ground;
  double friction = 0.0;
};

Eigen::Matrix3d rotation_of(dBodyID b) {
  const dReal* r = dBodyGetRotation(b);  // 3x4 row-major
  Eigen::Matrix3d m;
  m << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
  return m;
}

Eigen::Vector3d vec(const dReal* v) {
  return {v[0], v[1], v[2]};
}

void to_ode(const Eigen::Matrix3d& m, dMatrix3 r) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[i * 4 + j] = m(i, j);
    r[i * 4 + 3] = 0.0;
  }
}

double wrap(double a) {
  return std::remainder(a, 2.0 * M_PI);
}

std::string fmt(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

}  // namespace

struct Plant::Impl {
  RobotParams robot;
  PlantConfig config;
  TerrainMap terrain;

  dWorldID world = nullptr;
  // The world's own self-threaded (single-thread) stepping implementation: the same one ODE
  // falls back to without it, minus the per-step look-up of that default.
  dThreadingImplementationID threading = nullptr;
  dSpaceID robot_space = nullptr;
  dSpaceID terrain_space = nullptr;
  dJointGroupID contact_group = nullptr;
  dBodyID chassis = nullptr;
  dBodyID wheel[2] = {nullptr, nullptr};
  dJointID hinge[2] = {nullptr, nullptr};
  dJointFeedback feedback[2] = {};
  dGeomID ground = nullptr;
  dHeightfieldDataID heightfield_data = nullptr;  // destroyed after the geom (terrain_space)
  std::vector<GeomInfo> infos;                    // sized once; geoms point into it
  std::vector<std::size_t> ground_level_patches;  // flat patches at z = 0: replace the plane there

  double contact_erp = 0.2;
  double contact_cfm = 1e-5;
  unsigned long rand_state = 0;
  std::uint64_t steps = 0;
  bool dead = false;
  std::string death;

  double hinge_raw[2] = {0.0, 0.0};
  double wheel_angle[2] = {0.0, 0.0};
  double target[2] = {0.0, 0.0};
  double setpoint[2] = {0.0, 0.0};
  bool contact_wheel[2] = {false, false};
  bool contact_caster = false;
  bool contact_chassis = false;
  /// A disturbance acted in one of the physics steps of the current Plant::step() call: an
  /// impulse acts in one physics step, which is rarely a control period's last.
  bool push_active = false;
  std::uint64_t chassis_contact_steps = 0;
  /// FrictionNormal::previous_step: each contact's normal force after the last step, and the
  /// contacts of the step being solved (their joints' feedback), in fixed arrays: a contact
  /// beyond kMaxRemembered gets contact_law's N.
  struct RememberedContact {
    GeomKind robot_part = GeomKind::ground;
    dGeomID terrain = nullptr;
    int index = 0;              ///< its place among the pair's contacts this step
    double normal[3] = {0, 0, 0};
    double normal_force = 0.0;  ///< [N]
    double bound_normal_force = -1.0;  ///< the N of its friction bound this step; < 0: none [N]
  };
  static constexpr int kMaxRemembered = 32;
  RememberedContact remembered[kMaxRemembered];
  int n_remembered = 0;
  RememberedContact solving[kMaxRemembered];
  dJointFeedback solving_feedback[kMaxRemembered] = {};
  int n_solving = 0;
  /// The bodies before the step (friction_iterations) and the solves beyond a step's first.
  struct SavedBody {
    dReal position[3], quaternion[4], linear_velocity[3], angular_velocity[3];
  };
  SavedBody saved[3] = {};
  std::uint64_t friction_resolves = 0;
  std::vector<Disturbance> disturbances;
  // The state after the last physics step and a spare one: with an observer, each substep
  // fills the spare and the two swap roles (no copy of the state before the step).
  PlantState buffers[2];
  PlantState* state = &buffers[0];
  PlantState* spare = &buffers[1];

  Impl(const RobotParams& r, const Terrain& t, const PlantConfig& c)
      : robot(r), config(c), terrain((r.validate(), c.validate(), t)) {}

  ~Impl() {
    if (contact_group) dJointGroupDestroy(contact_group);
    if (robot_space) dSpaceDestroy(robot_space);
    if (terrain_space) dSpaceDestroy(terrain_space);
    if (heightfield_data) dGeomHeightfieldDataDestroy(heightfield_data);
    if (world) dWorldDestroy(world);
    if (threading) dThreadingFreeImplementation(threading);
  }

  void build(const Pose2<double>& start, std::uint64_t seed) {
    create_world(seed);
    // Geom info slots: 4 robot geoms, ground, patches, heightfield. Sized once so pointers stay
    // valid.
    infos.resize(6 + terrain.patches().size());
    build_terrain();
    const Eigen::Matrix3d rot = start_orientation(start);
    const SurfacePoint s = terrain.surface_at(start.x, start.y);
    const Eigen::Vector3d base(start.x, start.y, s.height);
    build_chassis(base, rot);
    build_wheels(base, rot);
    update_state(*state);
  }

  /// World, spaces, contact group, ODE's random seed and the contact ERP/CFM from the robot's
  /// stiffness and damping.
  void create_world(std::uint64_t seed) {
    world = dWorldCreate();
    dWorldSetGravity(world, config.gravity.x(), config.gravity.y(), config.gravity.z());
    dWorldSetQuickStepNumIterations(world, config.solver_iterations);
    dWorldSetAutoDisableFlag(world, 0);
    // NULL from an ODE built without its threading interface: the world keeps ODE's default.
    threading = dThreadingAllocateSelfThreadedImplementation();
    if (threading)
      dWorldSetStepThreadingImplementation(world, dThreadingImplementationGetFunctions(threading),
                                           threading);
    robot_space = dSimpleSpaceCreate(nullptr);
    terrain_space = dSimpleSpaceCreate(nullptr);
    contact_group = dJointGroupCreate(0);
    rand_state = static_cast<unsigned long>(seed);

    const double h = config.physics_dt;
    const double kp = robot.contact_stiffness;
    const double kd = robot.contact_damping;
    contact_erp = h * kp / (h * kp + kd);
    contact_cfm = 1.0 / (h * kp + kd);
  }

  /// The plane z = 0 and one static box per terrain section.
  void build_terrain() {
    const auto& patches = terrain.patches();
    ground = dCreatePlane(terrain_space, 0.0, 0.0, 1.0, 0.0);
    infos[4] = {GeomKind::ground, terrain.terrain().ground_friction};
    dGeomSetData(ground, &infos[4]);
    for (std::size_t i = 0; i < patches.size(); ++i) {
      const TerrainPatch& p = patches[i];
      const double ca = std::cos(p.slope);
      const double top = std::max(p.z0, p.z1());
      const double thick = std::max(0.02, (top + 0.02) * ca);  // reaches below z = 0
      dGeomID g = dCreateBox(terrain_space, p.length / ca, p.width, thick);
      const Eigen::Vector3d n = p.normal();
      const Eigen::Vector2d mid = p.origin + 0.5 * p.length * p.direction();
      const Eigen::Vector3d top_mid(mid.x(), mid.y(), 0.5 * (p.z0 + p.z1()));
      const Eigen::Vector3d c = top_mid - 0.5 * thick * n;
      dGeomSetPosition(g, c.x(), c.y(), c.z());
      const Eigen::Matrix3d rot = (Eigen::AngleAxisd(p.heading, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(-p.slope, Eigen::Vector3d::UnitY()))
                                      .toRotationMatrix();
      dMatrix3 r;
      to_ode(rot, r);
      dGeomSetRotation(g, r);
      infos[5 + i] = {GeomKind::patch, p.friction};
      dGeomSetData(g, &infos[5 + i]);
      if (p.slope == 0.0 && std::abs(p.z0) < 1e-9) ground_level_patches.push_back(i);
    }
    build_heightfield();
  }

  /// ODE's heightfield has its heights along local y, samples along local x (width) and z
  /// (depth), centred on the geom. Rotation: local x -> world x, y -> world z, z -> world -y,
  /// so ODE's depth row k is the grid's row rows - 1 - k (its cell diagonals then run from
  /// (c, r) to (c + 1, r + 1), as TerrainHeightfield::point_at assumes; tested against
  /// collide_terrain_at()). Its base reaches 5 cm below z = 0.
  void build_heightfield() {
    const TerrainHeightfield& hf = terrain.terrain().heightfield;
    if (hf.empty()) return;
    std::vector<double> ode(hf.rows * hf.cols);
    for (std::size_t k = 0; k < hf.rows; ++k)
      for (std::size_t c = 0; c < hf.cols; ++c) ode[k * hf.cols + c] = hf.at(c, hf.rows - 1 - k);
    const double lowest = *std::min_element(hf.heights.begin(), hf.heights.end());
    heightfield_data = dGeomHeightfieldDataCreate();
    dGeomHeightfieldDataBuildDouble(heightfield_data, ode.data(), 1, hf.size_x(), hf.size_y(),
                                    static_cast<int>(hf.cols), static_cast<int>(hf.rows), 1.0,
                                    0.0, lowest + 0.05, 0);
    dGeomID g = dCreateHeightfield(terrain_space, heightfield_data, 1);
    dGeomSetPosition(g, hf.origin.x() + 0.5 * hf.size_x(), hf.origin.y() + 0.5 * hf.size_y(), 0.0);
    Eigen::Matrix3d rot;
    rot << 1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0;
    dMatrix3 r;
    to_ode(rot, r);
    dGeomSetRotation(g, r);
    infos[5 + terrain.patches().size()] = {GeomKind::heightfield, hf.friction};
    dGeomSetData(g, &infos[5 + terrain.patches().size()]);
  }

  /// The robot's orientation on the surface under the start point: heading psi, z along the
  /// surface normal.
  Eigen::Matrix3d start_orientation(const Pose2<double>& start) const {
    const SurfacePoint s = terrain.surface_at(start.x, start.y);
    const Eigen::Vector3d n = s.normal;
    Eigen::Vector3d f(std::cos(start.psi), std::sin(start.psi), 0.0);
    f = (f - f.dot(n) * n).normalized();
    Eigen::Matrix3d rot;
    rot.col(0) = f;
    rot.col(1) = n.cross(f);
    rot.col(2) = n;
    return rot;
  }

  /// Chassis body (origin at the chassis CoM) with its box and caster geoms; base = base_link
  /// origin in the world [m], rot = base_link orientation.
  void build_chassis(const Eigen::Vector3d& base, const Eigen::Matrix3d& rot) {
    dMatrix3 r;
    to_ode(rot, r);
    chassis = dBodyCreate(world);
    dMass m;
    dMassSetBoxTotal(&m, robot.chassis_mass, robot.chassis_size.x(), robot.chassis_size.y(),
                     robot.chassis_size.z());
    dBodySetMass(chassis, &m);
    const Eigen::Vector3d pc = base + rot * robot.chassis_com;
    dBodySetPosition(chassis, pc.x(), pc.y(), pc.z());
    dBodySetRotation(chassis, r);
    dGeomID box = dCreateBox(robot_space, robot.chassis_size.x(), robot.chassis_size.y(),
                             robot.chassis_size.z());
    dGeomSetBody(box, chassis);
    const Eigen::Vector3d box_off = robot.chassis_center - robot.chassis_com;
    dGeomSetOffsetPosition(box, box_off.x(), box_off.y(), box_off.z());
    infos[3] = {GeomKind::chassis, robot.tyre_friction};
    dGeomSetData(box, &infos[3]);
    dGeomID caster = dCreateSphere(robot_space, robot.caster_radius);
    dGeomSetBody(caster, chassis);
    const Eigen::Vector3d caster_off =
        Eigen::Vector3d(robot.caster_position.x(), robot.caster_position.y(), robot.caster_radius) -
        robot.chassis_com;
    dGeomSetOffsetPosition(caster, caster_off.x(), caster_off.y(), caster_off.z());
    infos[2] = {GeomKind::caster, robot.caster_friction};
    dGeomSetData(caster, &infos[2]);
  }

  /// Both wheels (sphere geoms, disc inertia) on hinges with velocity motors.
  void build_wheels(const Eigen::Vector3d& base, const Eigen::Matrix3d& rot) {
    dMatrix3 r;
    to_ode(rot, r);
    for (int i = 0; i < 2; ++i) {
      const double side = i == 0 ? 1.0 : -1.0;  // left = +y
      wheel[i] = dBodyCreate(world);
      dMass mw;
      dMassSetCylinderTotal(&mw, robot.wheel_mass, 2, robot.wheel_radius, robot.wheel_width);
      dBodySetMass(wheel[i], &mw);
      const Eigen::Vector3d pw =
          base + rot * Eigen::Vector3d(0.0, side * 0.5 * robot.track, robot.wheel_radius);
      dBodySetPosition(wheel[i], pw.x(), pw.y(), pw.z());
      dBodySetRotation(wheel[i], r);
      dGeomID g = dCreateSphere(robot_space, robot.wheel_radius);
      dGeomSetBody(g, wheel[i]);
      infos[i] = {i == 0 ? GeomKind::wheel_left : GeomKind::wheel_right, robot.tyre_friction};
      dGeomSetData(g, &infos[i]);

      hinge[i] = dJointCreateHinge(world, nullptr);
      dJointAttach(hinge[i], wheel[i], chassis);  // rate = axis . (w_wheel - w_chassis)
      dJointSetHingeAnchor(hinge[i], pw.x(), pw.y(), pw.z());
      const Eigen::Vector3d axis = rot.col(1);
      dJointSetHingeAxis(hinge[i], axis.x(), axis.y(), axis.z());
      dJointSetHingeParam(hinge[i], dParamFMax, robot.wheel_max_torque);
      dJointSetHingeParam(hinge[i], dParamVel, 0.0);
      dJointSetFeedback(hinge[i], &feedback[i]);
      hinge_raw[i] = dJointGetHingeAngle(hinge[i]);
    }
  }

  // ---------------------------------------------------------------------------------------
  static void near_callback(void* data, dGeomID o1, dGeomID o2) {
    static_cast<Impl*>(data)->collide(o1, o2);
  }

  bool inside_ground_level_patch(const dReal* pos) const {
    if (terrain.terrain().heightfield.contains(pos[0], pos[1])) return true;
    const Eigen::Vector2d p(pos[0], pos[1]);
    for (std::size_t i : ground_level_patches)
      if (terrain.patches()[i].contains(p)) return true;
    return false;
  }

  /// A wheel or the caster on the heightfield: the exact contact (heightfield_contact.hpp says
  /// why not ODE's sphere-heightfield collider), as ODE would fill it for dCollide(rg, tg).
  int sphere_contact(dGeomID rg, dGeomID tg, dContactGeom& out) const {
    SphereContact c;
    if (!sphere_heightfield_contact(terrain.terrain().heightfield, vec(dGeomGetPosition(rg)),
                                    dGeomSphereGetRadius(rg), c))
      return 0;
    out = dContactGeom{};
    for (int i = 0; i < 3; ++i) {
      out.pos[i] = c.point[i];
      out.normal[i] = c.normal[i];  // into the robot's geom, as ODE's sphere-plane contact
    }
    out.depth = c.depth;
    out.g1 = rg;
    out.g2 = tg;
    out.side1 = out.side2 = -1;
    return 1;
  }

  /// The contact's normal force from its spring-damper law at the start of the step [N]:
  /// kp depth - kd v_sep, v_sep the velocity of the body's contact point along the normal
  /// (into the robot, so > 0 separates; the terrain is static); 0 when that pulls.
  double contact_law_normal(dBodyID body, const dContactGeom& g) const {
    dVector3 v;
    dBodyGetPointVel(body, g.pos[0], g.pos[1], g.pos[2], v);
    const double separating = v[0] * g.normal[0] + v[1] * g.normal[1] + v[2] * g.normal[2];
    return std::max(0.0, robot.contact_stiffness * g.depth - robot.contact_damping * separating);
  }

  void collide(dGeomID o1, dGeomID o2) {
    const auto* i1 = static_cast<const GeomInfo*>(dGeomGetData(o1));
    const auto* i2 = static_cast<const GeomInfo*>(dGeomGetData(o2));
    const bool first_is_robot = i1->kind != GeomKind::ground && i1->kind != GeomKind::patch &&
                                i1->kind != GeomKind::heightfield;
    dGeomID rg = first_is_robot ? o1 : o2;
    dGeomID tg = first_is_robot ? o2 : o1;
    const GeomInfo* ri = first_is_robot ? i1 : i2;
    const GeomInfo* ti = first_is_robot ? i2 : i1;

    constexpr int kMax = 16;
    dContactGeom cg[kMax];
    const int max = ri->kind == GeomKind::chassis ? config.max_chassis_contacts : 1;
    const bool sphere_on_heightfield =
        ti->kind == GeomKind::heightfield && ri->kind != GeomKind::chassis;
    const int n = sphere_on_heightfield ? sphere_contact(rg, tg, cg[0])
                                        : dCollide(rg, tg, max, cg, sizeof(dContactGeom));
    if (n <= 0) return;
    dBodyID body = dGeomGetBody(rg);
    const bool is_wheel = ri->kind == GeomKind::wheel_left || ri->kind == GeomKind::wheel_right;
    bool touched = false;
    for (int k = 0; k < n; ++k) {
      if (ti->kind == GeomKind::ground && inside_ground_level_patch(cg[k].pos))
        continue;  // a ground-level patch or the heightfield replaces the plane there
      touched = true;
      dContact c{};
      c.geom = cg[k];
      const double mu = std::min(ri->friction, ti->friction);
      double bound_n = -1.0;  // the N of the friction bound mu N [N]; < 0: no fixed bound
      if (config.friction_normal == PlantConfig::FrictionNormal::lcp) {
        c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
        c.surface.mu = mu;
      } else {
        c.surface.mode = dContactSoftERP | dContactSoftCFM;  // mu is then a force bound [N]
        double n = contact_law_normal(body, cg[k]);
        if (config.friction_normal == PlantConfig::FrictionNormal::previous_step)
          for (int q = 0; q < n_remembered; ++q)
            if (remembered[q].robot_part == ri->kind && remembered[q].terrain == tg &&
                remembered[q].index == k) {
              n = remembered[q].normal_force;
              break;
            }
        c.surface.mu = mu * n;
        if (mu > 0.0) bound_n = n;  // without friction no bound to hold
      }
      c.surface.soft_erp = contact_erp;
      c.surface.soft_cfm = contact_cfm;
      if (is_wheel) {
        const dReal* rw = dBodyGetRotation(body);
        const Eigen::Vector3d axle(rw[1], rw[5], rw[9]);  // body y in world
        const Eigen::Vector3d nrm = vec(cg[k].normal);
        Eigen::Vector3d dir = axle.cross(nrm);
        const double len = dir.norm();
        if (len > 1e-6) {
          dir /= len;
          c.surface.mode |= dContactFDir1;
          c.fdir1[0] = dir.x();
          c.fdir1[1] = dir.y();
          c.fdir1[2] = dir.z();
        }
      }
      dJointID j = dJointCreateContact(world, contact_group, &c);
      dJointAttach(j, body, nullptr);
      if (config.friction_normal == PlantConfig::FrictionNormal::previous_step &&
          n_solving < kMaxRemembered) {
        RememberedContact& r = solving[n_solving];
        r.robot_part = ri->kind;
        r.terrain = tg;
        r.index = k;
        r.bound_normal_force = bound_n;
        for (int d = 0; d < 3; ++d) r.normal[d] = cg[k].normal[d];
        dJointSetFeedback(j, &solving_feedback[n_solving]);
        ++n_solving;
      }
    }
    if (!touched) return;
    switch (ri->kind) {
      case GeomKind::wheel_left:
        contact_wheel[0] = true;
        break;
      case GeomKind::wheel_right:
        contact_wheel[1] = true;
        break;
      case GeomKind::caster:
        contact_caster = true;
        break;
      case GeomKind::chassis:
        contact_chassis = true;
        break;
      default:
        break;
    }
  }

  // ---------------------------------------------------------------------------------------
  void apply_disturbances(double t0, double t1, double dt) {
    if (disturbances.empty()) return;
    const Eigen::Matrix3d rot = rotation_of(chassis);
    const Eigen::Vector3d pc = vec(dBodyGetPosition(chassis));
    const Eigen::Vector3d base = pc - rot * robot.chassis_com;
    for (const Disturbance& d : disturbances) {
      double scale = 0.0;
      if (d.kind == Disturbance::Kind::impulse) {
        if (d.time >= t0 && d.time < t1) scale = 1.0 / dt;  // J / dt over one step
      } else {
        const double overlap = std::min(t1, d.time + d.duration) - std::max(t0, d.time);
        if (overlap > 0.0) scale = overlap / dt;
      }
      if (scale == 0.0) continue;
      push_active = true;
      Eigen::Vector3d f = scale * d.vector;
      if (d.frame == Disturbance::Frame::body) f = rot * f;
      const Eigen::Vector3d at = base + rot * d.point;
      dBodyAddForceAtPos(chassis, f.x(), f.y(), f.z(), at.x(), at.y(), at.z());
    }
    // Drop finished disturbances.
    disturbances.erase(std::remove_if(disturbances.begin(), disturbances.end(),
                                      [t1](const Disturbance& d) {
                                        const double end = d.kind == Disturbance::Kind::impulse
                                                               ? d.time
                                                               : d.time + d.duration;
                                        return end < t1;
                                      }),
                       disturbances.end());
  }

  void check_finite_and_sane() {
    const dBodyID bodies[3] = {chassis, wheel[0], wheel[1]};
    const char* names[3] = {"chassis", "left wheel", "right wheel"};
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d p = vec(dBodyGetPosition(bodies[i]));
      const Eigen::Vector3d v = vec(dBodyGetLinearVel(bodies[i]));
      const Eigen::Vector3d w = vec(dBodyGetAngularVel(bodies[i]));
      const dReal* q = dBodyGetQuaternion(bodies[i]);
      // The good path in one test: speeds within bounds (false for NaN/inf) and a finite sum of
      // position and quaternion (NaN/inf in any term, or an overflow, sends it to the full test).
      if (v.norm() <= config.blowup_speed && w.norm() <= config.blowup_angular_rate &&
          std::isfinite(p.sum() + q[0] + q[1] + q[2] + q[3]))
        continue;
      const bool finite = p.allFinite() && v.allFinite() && w.allFinite() && std::isfinite(q[0]) &&
                          std::isfinite(q[1]) && std::isfinite(q[2]) && std::isfinite(q[3]);
      // The good path builds no text (it runs every physics step).
      if (finite && v.norm() <= config.blowup_speed && w.norm() <= config.blowup_angular_rate)
        continue;
      std::ostringstream why;
      if (!finite) {
        why << "non-finite state: position " << fmt(p) << ", velocity " << fmt(v)
            << ", angular velocity " << fmt(w);
      } else if (!(v.norm() <= config.blowup_speed)) {
        why << "speed " << v.norm() << " m/s exceeds PlantConfig.blowup_speed "
            << config.blowup_speed << " m/s";
      } else if (!(w.norm() <= config.blowup_angular_rate)) {
        why << "angular rate " << w.norm() << " rad/s exceeds PlantConfig.blowup_angular_rate "
            << config.blowup_angular_rate << " rad/s";
      }
      if (!why.str().empty()) {
        dead = true;
        std::ostringstream s;
        s << "physics blow-up at t = " << static_cast<double>(steps) * config.physics_dt
          << " s (physics step " << steps << "): " << names[i] << " " << why.str()
          << "; check physics_dt, masses, contact stiffness/damping and torque limits";
        death = s.str();
        throw PhysicsBlowUp(death);
      }
    }
  }

  void update_wheel_angles() {
    for (int i = 0; i < 2; ++i) {
      const double raw = dJointGetHingeAngle(hinge[i]);
      wheel_angle[i] += wrap(raw - hinge_raw[i]);
      hinge_raw[i] = raw;
    }
  }

  /// Fills every field of `s` from the bodies after the last physics step.
  void update_state(PlantState& s) {
    s.time = static_cast<double>(steps) * config.physics_dt;
    const Eigen::Matrix3d rot = rotation_of(chassis);
    const dReal* q = dBodyGetQuaternion(chassis);
    s.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    s.rotation = rot;
    const Eigen::Vector3d pc = vec(dBodyGetPosition(chassis));
    const Eigen::Vector3d vc = vec(dBodyGetLinearVel(chassis));
    const Eigen::Vector3d w = vec(dBodyGetAngularVel(chassis));
    s.position = pc - rot * robot.chassis_com;
    s.velocity_world = vc + w.cross(s.position - pc);
    s.velocity_body = rot.transpose() * s.velocity_world;
    s.angular_velocity_world = w;
    s.angular_velocity_body = rot.transpose() * w;
    const Eigen::Vector3d xb = rot.col(0);
    s.yaw = std::atan2(xb.y(), xb.x());
    s.pitch = std::asin(std::max(-1.0, std::min(1.0, xb.z())));
    s.roll = std::atan2(rot(2, 1), rot(2, 2));
    s.ground_speed =
        s.velocity_world.x() * std::cos(s.yaw) + s.velocity_world.y() * std::sin(s.yaw);
    const double mc = robot.chassis_mass;
    const double mw = robot.wheel_mass;
    const Eigen::Vector3d p0 = vec(dBodyGetPosition(wheel[0]));
    const Eigen::Vector3d p1 = vec(dBodyGetPosition(wheel[1]));
    const Eigen::Vector3d v0 = vec(dBodyGetLinearVel(wheel[0]));
    const Eigen::Vector3d v1 = vec(dBodyGetLinearVel(wheel[1]));
    const double mt = robot.total_mass();
    s.com_position = (mc * pc + mw * (p0 + p1)) / mt;
    s.com_velocity = (mc * vc + mw * (v0 + v1)) / mt;
    WheelState* ws[2] = {&s.left, &s.right};
    for (int i = 0; i < 2; ++i) {
      ws[i]->angle = wheel_angle[i];
      ws[i]->speed = dJointGetHingeAngleRate(hinge[i]);
      ws[i]->target = target[i];
      ws[i]->setpoint = setpoint[i];
      ws[i]->torque = vec(feedback[i].t1).dot(rot.col(1));
      ws[i]->in_contact = contact_wheel[i];
    }
    s.caster_in_contact = contact_caster;
    s.chassis_in_contact = contact_chassis;
    s.chassis_contact_steps = chassis_contact_steps;
    s.push_active = push_active;
  }

  /// FrictionNormal::previous_step: the normal force of each contact just solved, the force on
  /// the robot's body along the contact normal (which points into the robot's geom) [N].
  /// Whether every one is within PlantConfig::kFrictionBoundTolerance of the N its bound used.
  bool remember_contact_forces() {
    bool held = true;
    for (int q = 0; q < n_solving; ++q) {
      const dReal* f = solving_feedback[q].f1;
      const double* nrm = solving[q].normal;
      const double n = std::max(0.0, f[0] * nrm[0] + f[1] * nrm[1] + f[2] * nrm[2]);
      const double bound = solving[q].bound_normal_force;
      if (bound >= 0.0 &&
          std::abs(n - bound) > std::max(0.5, PlantConfig::kFrictionBoundTolerance * n))
        held = false;
      solving[q].normal_force = n;
      remembered[q] = solving[q];
    }
    n_remembered = n_solving;
    n_solving = 0;
    return held;
  }

  /// The bodies' poses and velocities, for solving a step again (friction_iterations).
  void save_bodies() {
    for (int b = 0; b < 3; ++b) {
      const dBodyID body = b == 0 ? chassis : wheel[b - 1];
      std::copy_n(dBodyGetPosition(body), 3, saved[b].position);
      std::copy_n(dBodyGetQuaternion(body), 4, saved[b].quaternion);
      std::copy_n(dBodyGetLinearVel(body), 3, saved[b].linear_velocity);
      std::copy_n(dBodyGetAngularVel(body), 3, saved[b].angular_velocity);
    }
  }

  void restore_bodies() {
    for (int b = 0; b < 3; ++b) {
      const dBodyID body = b == 0 ? chassis : wheel[b - 1];
      const SavedBody& s = saved[b];
      dBodySetPosition(body, s.position[0], s.position[1], s.position[2]);
      dBodySetQuaternion(body, s.quaternion);
      dBodySetLinearVel(body, s.linear_velocity[0], s.linear_velocity[1], s.linear_velocity[2]);
      dBodySetAngularVel(body, s.angular_velocity[0], s.angular_velocity[1],
                         s.angular_velocity[2]);
    }
  }

  void substep() {
    const double dt = config.physics_dt;
    const double t0 = static_cast<double>(steps) * dt;
    const double t1 = static_cast<double>(steps + 1) * dt;
    apply_disturbances(t0, t1, dt);
    // Motor driver speed ramp.
    const double dw = robot.wheel_max_acceleration * dt;
    for (int i = 0; i < 2; ++i) {
      const double next = setpoint[i] + std::max(-dw, std::min(dw, target[i] - setpoint[i]));
      if (next != setpoint[i]) {
        setpoint[i] = next;
        dJointSetHingeParam(hinge[i], dParamVel, next);
      }
    }
    const int resolves = config.friction_normal == PlantConfig::FrictionNormal::previous_step
                             ? config.friction_iterations
                             : 0;
    if (resolves > 0) save_bodies();
    for (int k = 0;; ++k) {
      contact_wheel[0] = contact_wheel[1] = contact_caster = contact_chassis = false;
      dSpaceCollide2(reinterpret_cast<dGeomID>(robot_space),
                     reinterpret_cast<dGeomID>(terrain_space), this, &Impl::near_callback);
      if (config.solver == PlantConfig::Solver::exact)
        dWorldStep(world, dt);
      else
        dWorldQuickStep(world, dt);
      const bool bounds_held = remember_contact_forces();
      dJointGroupEmpty(contact_group);
      if (bounds_held || k == resolves) break;
      restore_bodies();  // again from the same state, the forces just solved as the bounds
      apply_disturbances(t0, t1, dt);
      ++friction_resolves;
    }
    ++steps;
    if (contact_chassis) ++chassis_contact_steps;
    check_finite_and_sane();
    update_wheel_angles();
  }
};

// -------------------------------------------------------------------------------------------
Plant::Plant(const RobotParams& robot, const Terrain& terrain, const PlantConfig& config,
             const Pose2<double>& start, std::uint64_t seed) {
  if (!std::isfinite(start.x) || !std::isfinite(start.y) || !std::isfinite(start.psi))
    throw std::invalid_argument("Plant: start pose must be finite");
  init_ode();
  impl_ = std::make_unique<Impl>(robot, terrain, config);
  impl_->build(start, seed);
}

Plant::~Plant() = default;
Plant::Plant(Plant&&) noexcept = default;
Plant& Plant::operator=(Plant&&) noexcept = default;

void Plant::set_wheel_speed_targets(double left, double right) {
  if (!std::isfinite(left) || !std::isfinite(right))
    throw std::invalid_argument("Plant::set_wheel_speed_targets: targets must be finite [rad/s]");
  const double lim = impl_->robot.wheel_max_speed;
  impl_->target[0] = std::max(-lim, std::min(lim, left));
  impl_->target[1] = std::max(-lim, std::min(lim, right));
  impl_->state->left.target = impl_->target[0];
  impl_->state->right.target = impl_->target[1];
}

void Plant::step(double dt, PhysicsStepObserver* observer) {
  Impl& m = *impl_;
  if (m.dead) throw PhysicsBlowUp("Plant::step: the plant blew up earlier: " + m.death);
  const double h = m.config.physics_dt;
  const double ratio = dt / h;
  const double n_real = std::round(ratio);
  if (!std::isfinite(dt) || dt < 0.0 || std::abs(ratio - n_real) > 1e-6 * std::max(1.0, n_real))
    throw std::invalid_argument("Plant::step: dt = " + std::to_string(dt) +
                                " s must be a whole multiple of physics_dt = " + std::to_string(h) +
                                " s");
  const auto n = static_cast<std::uint64_t>(n_real);
  m.push_active = false;  // set by any of this call's physics steps
  dRandSetSeed(m.rand_state);
  try {
    for (std::uint64_t i = 0; i < n; ++i) {
      if (observer) {
        m.substep();
        m.update_state(*m.spare);
        observer->on_physics_step(*m.state, *m.spare, h);
        std::swap(m.state, m.spare);
      } else {
        m.substep();
      }
    }
  } catch (...) {
    m.rand_state = dRandGetSeed();
    throw;
  }
  m.rand_state = dRandGetSeed();
  if (!observer) m.update_state(*m.state);
}

void Plant::schedule(const Disturbance& d) {
  d.validate();
  if (d.time < time() - 1e-12)
    throw std::invalid_argument("Plant::schedule: Disturbance.time " + std::to_string(d.time) +
                                " s is in the past (now " + std::to_string(time()) + " s)");
  impl_->disturbances.push_back(d);
}

void Plant::apply(Disturbance d) {
  d.time = time();
  schedule(d);
}

const PlantState& Plant::state() const noexcept {
  return *impl_->state;
}
double Plant::time() const noexcept {
  return impl_->state->time;
}
const RobotParams& Plant::robot() const noexcept {
  return impl_->robot;
}
const PlantConfig& Plant::config() const noexcept {
  return impl_->config;
}
const TerrainMap& Plant::terrain() const noexcept {
  return impl_->terrain;
}
std::uint64_t Plant::physics_steps() const noexcept {
  return impl_->steps;
}
std::uint64_t Plant::friction_resolves() const noexcept {
  return impl_->friction_resolves;
}

SurfacePoint Plant::collide_terrain_at(double x, double y) const {
  const Impl& m = *impl_;
  constexpr double kTop = 100.0;  // ray start [m], above any terrain the loaders accept
  dGeomID ray = dCreateRay(nullptr, 2.0 * kTop);
  dGeomRaySet(ray, x, y, kTop, 0.0, 0.0, -1.0);
  SurfacePoint out;
  out.height = -INFINITY;
  const int n = dSpaceGetNumGeoms(m.terrain_space);
  for (int i = 0; i < n; ++i) {
    dGeomID g = dSpaceGetGeom(m.terrain_space, i);
    dContactGeom c;
    if (dCollide(ray, g, 1, &c, sizeof(dContactGeom)) < 1) continue;
    const auto* info = static_cast<const GeomInfo*>(dGeomGetData(g));
    if (info->kind == GeomKind::ground && m.inside_ground_level_patch(c.pos)) continue;
    if (c.pos[2] <= out.height) continue;
    out.height = c.pos[2];
    out.normal = vec(c.normal);
    if (out.normal.z() < 0.0) out.normal = -out.normal;  // upward whichever geom came first
    out.gradient = Eigen::Vector2d(-out.normal.x(), -out.normal.y()) / out.normal.z();
    out.friction = info->friction;
    out.patch = info->kind == GeomKind::ground        ? -1
                : info->kind == GeomKind::heightfield ? SurfacePoint::kHeightfield
                                                      : static_cast<int>(info - &m.infos[5]);
  }
  dGeomDestroy(ray);
  return out;
}

}  // namespace sim
}  // namespace lpv_tracker
