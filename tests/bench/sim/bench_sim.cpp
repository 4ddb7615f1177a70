// bench_sim: what one 1 ms cycle of the arm simulator costs, against the baseline of a bare
// mj_step of the same MuJoCo model in the same run (HIT arm, solar-panel scene, the
// experiment's model mismatch and friction, RK4). Cases, interleaved round by round so that
// machine load hits them alike:
//   mj_step          MuJoCo alone on a copy of the model (the baseline)
//   mj_step euler    the same with the semi-implicit Euler integrator, for scale
//   plant step       ArmPlant::step: torques in, one step
//   truth            ArmPlant::compute_truth: capsule-obstacle distances and contacts
//   bus cycle        a command frame through BusSimulator (decode, joint side, step, status
//                    frame encoded and sent over UDP on 127.0.0.1), as in a lockstep run
// Prints median, p99 and max per case and each median over the baseline's; then the depth
// sensor's scan (160 x 120 rays into the same world) for scale.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "bus_simulator.hpp"
#include "depth_camera.hpp"
#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/ppseco/udp_transport.hpp"
#include "selfmotion/sim/robot_description.hpp"

namespace {

using namespace selfmotion;
using Clock = std::chrono::steady_clock;

struct Samples {
  const char* name;
  std::vector<double> us;
  double quantile(double q) {
    std::sort(us.begin(), us.end());
    return us[static_cast<std::size_t>(q * static_cast<double>(us.size() - 1))];
  }
};

template <class F>
void time_one(Samples& s, F&& f) {
  const auto t0 = Clock::now();
  f();
  s.us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 20000;
  const std::string root = SELFMOTION_SOURCE_DIR;
  const scene::Scene scene = scene::load_scene_file(root + "/configs/scenes/solar_panel.yaml");
  const sim::RobotDescription robot = sim::load_robot("", scene, "");
  sim::ModelOptions mo;
  mo.mass_scale = mo.inertia_scale = 1.05;
  mo.viscous_friction = 0.5;
  mo.coulomb_friction = 0.3;
  const auto model = sim::build_model(robot, scene, mo);

  sim::Vector7 q0;
  q0 << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;
  q0 *= M_PI / 180.0;
  arm::ArmData data(*robot.arm);
  arm::forward_kinematics(*robot.arm, data, q0);
  arm::gravity_torques(*robot.arm, data);
  const sim::Vector7 tau = data.g;

  // Baselines: bare MuJoCo on copies of the same model.
  mjModel* bare = mj_copyModel(nullptr, model->model());
  mjData* bare_data = mj_makeData(bare);
  mjModel* euler = mj_copyModel(nullptr, model->model());
  euler->opt.integrator = mjINT_EULER;
  mjData* euler_data = mj_makeData(euler);
  for (mjData* d : {bare_data, euler_data}) {
    for (int j = 0; j < 7; ++j) {
      d->qpos[model->qpos_address()[j]] = q0[j];
      d->qfrc_applied[model->dof_address()[j]] = tau[j];
    }
  }

  sim::ArmPlant plant(model);
  plant.reset(q0);
  sim::ArmPlant bus_plant(model);
  sim::JointSideConfig jc;
  jc.limits = robot.limits;
  jc.enforce_limits = false;
  sim::JointSide joints(jc);
  ppseco::UdpTransport sink({{"127.0.0.1", 0}, {"127.0.0.1", 9}});
  ppseco::UdpTransport sim_socket({{"127.0.0.1", 0}, {"127.0.0.1", sink.local_port()}});
  sim::BusSimulator bus(bus_plant, joints, sim_socket, {}, sim::Clocking::kLockstep);
  bus.reset(q0);

  std::uint8_t frame[ppseco::kMaxFrameSize], drained[ppseco::kMaxFrameSize];
  ppseco::CommandFrame command;
  for (int j = 0; j < 7; ++j) {
    command.joints[j] = {static_cast<std::uint8_t>(j + 1), ppseco::JointMode::torque, ppseco::command_flags::kEnable,
                         tau[j], 0.0};
  }
  command.watchdog_cycles = 50;

  Samples s_bare{"mj_step", {}}, s_euler{"mj_step euler", {}}, s_plant{"plant step", {}}, s_truth{"truth", {}},
      s_bus{"bus cycle", {}};
  sim::Truth truth;
  const int warmup = 1000;
  for (int k = 0; k < steps + warmup; ++k) {
    command.sequence = static_cast<std::uint32_t>(k + 1);
    command.cycle = static_cast<std::uint64_t>(k + 1);
    const std::size_t n = ppseco::encode(command, frame);
    const bool keep = k >= warmup;
    Samples b{"", {}}, e{"", {}}, p{"", {}}, t{"", {}}, c{"", {}};
    time_one(keep ? s_bare : b, [&] { mj_step(bare, bare_data); });
    time_one(keep ? s_euler : e, [&] { mj_step(euler, euler_data); });
    time_one(keep ? s_plant : p, [&] { plant.step(tau); });
    time_one(keep ? s_truth : t, [&] { plant.compute_truth(truth); });
    time_one(keep ? s_bus : c, [&] { bus.on_datagram({frame, n}); });
    while (sink.receive(drained, std::chrono::microseconds(0)).status == ppseco::TransportStatus::ok) {
    }
  }

  const double base = s_bare.quantile(0.5);
  std::printf("arm simulator, HIT arm in the solar-panel scene, RK4 at %.1f ms, %d steps (%zu capsules, %zu obstacles)\n",
              model->model()->opt.timestep * 1e3, steps, model->capsules().size(), model->obstacles().size());
  std::printf("%-14s %10s %10s %10s %12s\n", "case", "median us", "p99 us", "max us", "x mj_step");
  for (Samples* s : {&s_bare, &s_euler, &s_plant, &s_truth, &s_bus}) {
    const double med = s->quantile(0.5), p99 = s->quantile(0.99), max = s->quantile(1.0);
    std::printf("%-14s %10.2f %10.2f %10.2f %12.2f\n", s->name, med, p99, max, med / base);
  }
  std::printf("final truth: min distance %.4f m, contacts %d\n", truth.min_distance, truth.contacts);

  sim::CameraConfig cc;  // docs/components/depth_sensor.md's example: the panel and the arm in view
  cc.position_B = Eigen::Vector3d(0.6, 0.9, 0.1);
  cc.look_at_B = Eigen::Vector3d(-0.14, 0.25, -0.3);
  sim::DepthCamera camera(model, cc);
  std::vector<float> xyz(static_cast<std::size_t>(camera.pixels()) * 3);
  // The culled cast against one mj_ray per pixel (the reference it is tested against), in turns.
  Samples s_scan{"depth scan", {}}, s_scan_ref{"  by mj_ray", {}};
  int hits = 0, hits_ref = 0;
  for (int k = 0; k < 200; ++k) {
    time_one(s_scan, [&] { hits = camera.render(q0, xyz.data()); });
    time_one(s_scan_ref, [&] { hits_ref = camera.render_mj_ray(q0, xyz.data()); });
  }
  std::printf("%-14s %10.0f %10.0f %10.0f   (%d x %d rays, %d hits)\n", s_scan.name, s_scan.quantile(0.5),
              s_scan.quantile(0.99), s_scan.quantile(1.0), cc.width, cc.height, hits);
  std::printf("%-14s %10.0f %10.0f %10.0f   (%d hits; the culled cast %.1fx faster)\n", s_scan_ref.name,
              s_scan_ref.quantile(0.5), s_scan_ref.quantile(0.99), s_scan_ref.quantile(1.0), hits_ref,
              s_scan_ref.quantile(0.5) / s_scan.quantile(0.5));
  mj_deleteData(bare_data);
  mj_deleteModel(bare);
  mj_deleteData(euler_data);
  mj_deleteModel(euler);
  return 0;
}
