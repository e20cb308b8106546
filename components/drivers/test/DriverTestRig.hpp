#pragma once
// Test support for the driver tests, the no-heap test and the benchmark: simulated rover nodes that
// produce correct frames (wheel encoders of either model, suspension, IMU, heartbeats) at given
// times, and a rig that owns a topology with the router and the drivers on a SimClock.
// Allocation-free after construction (the encoders write into caller frames).
#include <cmath>
#include <cstdint>

#include "components/drivers/CanRouter.hpp"
#include "components/drivers/DriveCommandPublisher.hpp"
#include "components/drivers/ImuDriver.hpp"
#include "components/drivers/WheelEncoderDriver.hpp"
#include "components/drivers/test/TestCanBus.hpp"
#include "components/framework/Topology.hpp"

namespace slipnav::testrig {

constexpr double kPi = 3.14159265358979323846;

// One simulated wheel node: integrates a wheel angle and emits encoder frames.
struct WheelNode {
  RoverModel::Kind kind = RoverModel::Kind::RockerBogie6;
  int wheel = 0;
  std::uint32_t ticks_per_rev = 4096;
  double angle_rad = 0;        // true angle
  double tick_offset = 0;      // count at angle 0 (to start near a wrap)
  double rate_rad_s = 0;
  std::uint8_t counter = 0;
  rover_can::WheelStatus status = rover_can::WheelStatus::Ok;

  std::uint32_t ticks() const {
    const double t = std::floor(angle_rad * ticks_per_rev / (2 * kPi) + tick_offset);
    const double mod = kind == RoverModel::Kind::RockerBogie6 ? 16777216.0 : 4294967296.0;
    double m = std::fmod(t, mod);
    if (m < 0) m += mod;
    return static_cast<std::uint32_t>(m);
  }
  // Advances the angle by dt and writes the next frame (counter +1), stamped t_ns.
  CanFrame frame(std::int64_t t_ns, double dt_s) {
    angle_rad += rate_rad_s * dt_s;
    rover_can::WheelEncoderMsg m;
    m.kind = kind;
    m.wheel = static_cast<std::uint8_t>(wheel);
    m.ticks = ticks();
    m.speed_rad_s = rate_rad_s;
    m.motor_current_a = kind == RoverModel::Kind::RockerBogie6 ? 1.5 : 0.0;
    m.status = status;
    m.counter = counter;
    counter = static_cast<std::uint8_t>((counter + 1) & 0x0F);
    CanFrame f;
    (void)rover_can::encode_wheel_encoder(m, f);
    f.stamp_ns = t_ns;
    return f;
  }
};

inline void imu_frames(double pitch_rad, double roll_rad, std::uint8_t counter, std::int64_t t_ns, CanFrame (&out)[3],
                       rover_can::ImuStatus status = rover_can::ImuStatus::Ok) {
  rover_can::ImuMsg m;
  // Gravity in the rover frame for the given attitude (see ImuDriver.hpp).
  m.gravity_dir[0] = -std::sin(pitch_rad);
  m.gravity_dir[1] = -std::sin(roll_rad) * std::cos(pitch_rad);
  m.gravity_dir[2] = -std::cos(roll_rad) * std::cos(pitch_rad);
  for (int i = 0; i < 3; ++i) m.accel_mps2[i] = -9.80665 * m.gravity_dir[i];
  m.gyro_rad_s[0] = 0.01;
  m.gyro_rad_s[1] = -0.02;
  m.gyro_rad_s[2] = 0.3;
  m.temperature_c = 24.5;
  m.status = status;
  m.counter = counter;
  (void)rover_can::encode_imu(m, out);
  for (auto& f : out) f.stamp_ns = t_ns;
}

inline RoverModel model_of(RoverModel::Kind kind) {
  RoverModel m;
  m.kind = kind;
  m.wheel_count = kind == RoverModel::Kind::RockerBogie6 ? 6 : 2;
  return m;
}

struct Rig {
  explicit Rig(RoverModel::Kind kind = RoverModel::Kind::RockerBogie6, const CanRouterConfig& rc = CanRouterConfig{})
      : router(bus, rc), wheels(make_wheel_config(kind)), publisher(bus) {}
  static WheelEncoderConfig make_wheel_config(RoverModel::Kind kind) {
    WheelEncoderConfig c;
    c.model = model_of(kind);
    return c;
  }
  Status init() {
    Status s = wheels.attach(router);
    if (s == Status::Ok) s = imu.attach(router);
    if (s == Status::Ok) s = router.watch_node(rover_can::node::kImu);
    if (s == Status::Ok) s = topology.add(router);
    if (s == Status::Ok) s = topology.add(wheels);
    if (s == Status::Ok) s = topology.add(imu);
    if (s == Status::Ok) s = topology.add(publisher);
    if (s == Status::Ok) s = topology.init_all(4096);
    return s;
  }
  // One 100 Hz cycle at t_ns: router, then the drivers, then the publisher.
  void cycle(std::int64_t t_ns, std::uint32_t budget_units = 0) {
    clock.set_ns(t_ns);
    WorkBudget budget(budget_units);
    CycleContext ctx;
    ctx.tick = tick++;
    ctx.now_ns = t_ns;
    ctx.budget = &budget;
    router.step(ctx);
    wheels.step(ctx);
    imu.step(ctx);
    publisher.step(ctx);
    drain();
  }
  // Events are drained into a fixed log after every cycle; count() looks a driver event (local id
  // of driver_event, raised by any of the four drivers) up there.
  void drain() {
    Event e;
    while (events.pop(e)) {
      if (log_count < kLogCapacity) log[log_count++] = e;
    }
  }
  std::uint64_t count(std::uint8_t local_id) const {
    std::uint64_t n = 0;
    for (std::size_t i = 0; i < log_count; ++i) n += is_driver_event(log[i], local_id) ? 1 : 0;
    return n;
  }
  const Event* last(std::uint8_t local_id) const {
    for (std::size_t i = log_count; i > 0; --i) {
      if (is_driver_event(log[i - 1], local_id)) return &log[i - 1];
    }
    return nullptr;
  }

  bool is_driver_event(const Event& e, std::uint8_t local_id) const {
    const bool from_driver = e.component == router.id() || e.component == wheels.id() || e.component == imu.id() ||
                             e.component == publisher.id();
    return from_driver && e.code == event_id(static_cast<std::uint16_t>(e.component << 8), local_id);
  }

  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  Topology topology{clock, events, telemetry};
  TestCanBus bus;
  CanRouter router;
  WheelEncoderDriver wheels;
  ImuDriver imu;
  DriveCommandPublisher publisher;
  std::uint64_t tick = 0;
  static constexpr std::size_t kLogCapacity = 4096;
  Event log[kLogCapacity];
  std::size_t log_count = 0;
};

}  // namespace slipnav::testrig
