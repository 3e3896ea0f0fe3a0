//! The hand's joint servos: every actuator's motor, driver, sensor and PID, stepped together at
//! the control rate.
//!
//! # Timing
//! A control step of period `T` (1 ms in `data/control.toml`): each actuator's sensor is read
//! at `t_k`, its PID computes the command, and the driver's terminal voltage (saturated, current
//! limited; re-evaluated every sub-step, as the current limit depends on the back-EMF) drives
//! the motor over `[t_k, t_k + T)` in `electrical_substeps` exact sub-steps (see
//! [`crate::motor`]); the load torque is held over the step. `T` = 1 ms is well below the
//! closed loop's time scales (natural frequencies of 30-45 rad/s with the shipped gains); the
//! 100 us sub-steps resolve the stops of the stick-slip friction and the driver's current
//! limit (evaluated per sub-step).
//!
//! # Signs and units
//! Everything is per actuator, at its output: positions (rad), velocities (rad/s), torques
//! (N m), motor currents (A), terminal voltages (V). A load torque is the torque the motor must
//! deliver to hold the load (positive opposes positive motion). Joint torques from contact
//! forces (`tau_q = J^T f` of the grasp analysis, the torque each joint must exert) map to the
//! actuators by the coupling's transpose, `tau_u = A^T tau_q`
//! ([`HandServo::load_from_joint_torques`]): the index/ring swing actuator carries the sum of
//! both swing joints' torques, each times its ratio.

use nalgebra::DMatrix;
use orchard_model::{ActuatorVector, Coupling, HandModel, JointVector};
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::driver::Driver;
use crate::error::ControlError;
use crate::inertia::link_load_inertia;
use crate::motor::{DcMotor, MotorIntegrator, MotorSource, MotorState};
use crate::params::ControlParams;
use crate::pid::{ControllerOutput, JointController};
use crate::sensor::AngleSensor;
use crate::stiffness::ServoStiffness;
use crate::trajectory::Trajectory;

/// The inputs of one control step, one entry per actuator.
#[derive(Clone, Debug, PartialEq)]
pub struct ServoInputs {
    /// Reference positions, rad.
    pub reference: ActuatorVector,
    /// Reference velocities, rad/s (for the back-EMF feed-forward and the derivative term).
    pub reference_velocity: ActuatorVector,
    /// Torques the grasp analysis expects the actuators to exert, N m (the feed-forward).
    pub feedforward_torque: ActuatorVector,
    /// Load torques the motors must deliver, N m.
    pub load_torque: ActuatorVector,
}

impl ServoInputs {
    /// All zero, for `n` actuators.
    pub fn zeros(n: usize) -> ServoInputs {
        ServoInputs {
            reference: ActuatorVector::zeros(n),
            reference_velocity: ActuatorVector::zeros(n),
            feedforward_torque: ActuatorVector::zeros(n),
            load_torque: ActuatorVector::zeros(n),
        }
    }
    /// Holding `reference`, without feed-forward or load.
    pub fn holding(reference: &ActuatorVector) -> ServoInputs {
        let mut s = ServoInputs::zeros(reference.len());
        s.reference = reference.clone();
        s
    }
}

#[derive(Clone, Debug)]
struct Channel {
    integrator: MotorIntegrator,
    driver: Driver,
    sensor: AngleSensor,
    controller: JointController,
    state: MotorState,
    measured: f64,
    output: ControllerOutput,
    terminal_voltage: f64,
}

/// The servos of all actuators of a hand. Build with [`HandServo::new`].
#[derive(Clone, Debug)]
pub struct HandServo {
    names: Vec<String>,
    coupling: Coupling,
    channels: Vec<Channel>,
    period: f64,
    substeps: usize,
    steps: u64,
    rng: ChaCha8Rng,
}

impl HandServo {
    /// The servos of `model`'s actuators with `params`, at rest at zero, the sensor noise drawn
    /// from a ChaCha8 stream seeded with `seed`. Errors (located, see [`ControlError`]): bad
    /// parameter values, an `[actuators.<name>]` entry naming no actuator of the model, an
    /// actuator without gear data, motor data contradicting the model's (stall current, stall
    /// torque, gearbox efficiency).
    pub fn new(
        model: &HandModel,
        params: &ControlParams,
        seed: u64,
    ) -> Result<HandServo, ControlError> {
        params.validate()?;
        let loc = params.locator();
        for name in params.actuators.keys() {
            if model.actuator_id(name).is_none() {
                return Err(loc.invalid(
                    &format!("actuators.{name}"),
                    "",
                    format!(
                        "no actuator '{name}' in model '{}' (actuators: {})",
                        model.name(),
                        model
                            .actuators()
                            .iter()
                            .map(|a| a.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
        }
        let period = params.period_s();
        let substeps = params.electrical_substeps;
        let link_inertia = link_load_inertia(model);
        let mut channels = Vec::with_capacity(model.actuator_count());
        for (a, actuator) in model.actuators().iter().enumerate() {
            let p = params.for_actuator(&actuator.name);
            let motor_params = &params.motors[&p.motor];
            let src = MotorSource {
                locator: &loc,
                table: format!("motors.{}", p.motor),
                model_element: format!("actuator '{}' of model '{}'", actuator.name, model.name()),
                tolerance: params.consistency_tolerance,
            };
            let load_inertia = p.load_inertia_kg_m2.unwrap_or(link_inertia[a]);
            let motor = DcMotor::from_model(actuator, motor_params, load_inertia, &src)?;
            let driver = Driver::new(&p.driver);
            let controller = JointController::new(&p.pid, &motor, &driver, period);
            let integrator = MotorIntegrator::new(motor, period / substeps as f64)?;
            channels.push(Channel {
                integrator,
                driver,
                sensor: AngleSensor::new(&p.sensor),
                controller,
                state: MotorState::default(),
                measured: 0.0,
                output: ControllerOutput::default(),
                terminal_voltage: 0.0,
            });
        }
        let mut servo = HandServo {
            names: model.actuators().iter().map(|a| a.name.clone()).collect(),
            coupling: model.coupling().clone(),
            channels,
            period,
            substeps,
            steps: 0,
            rng: ChaCha8Rng::seed_from_u64(seed),
        };
        servo.reset(&model.zero_actuators())?;
        Ok(servo)
    }

    /// Puts every actuator at rest at `positions` (rad), with zero current, clears the
    /// controllers (the derivative filter restarts from the noiseless reading) and the clock.
    pub fn reset(&mut self, positions: &ActuatorVector) -> Result<(), ControlError> {
        self.check_len("positions", positions)?;
        for (c, &u) in self.channels.iter_mut().zip(positions.as_slice()) {
            c.state = MotorState {
                angle_rad: u,
                velocity_rad_per_s: 0.0,
                current_a: 0.0,
            };
            c.measured = c.sensor.read_with(u, 0.0);
            c.controller.reset(c.measured);
            c.output = ControllerOutput::default();
            c.terminal_voltage = 0.0;
        }
        self.steps = 0;
        Ok(())
    }

    fn check_len(&self, what: &str, v: &ActuatorVector) -> Result<(), ControlError> {
        if v.len() == self.channels.len() {
            Ok(())
        } else {
            Err(ControlError::argument(
                what,
                format!("{} entries for {} actuators", v.len(), self.channels.len()),
            ))
        }
    }

    /// One control step holding `reference` (rad) with zero reference velocity.
    ///
    /// # Panics
    /// If a vector's length is not the actuator count.
    pub fn step(
        &mut self,
        reference: &ActuatorVector,
        feedforward_torque: &ActuatorVector,
        load_torque: &ActuatorVector,
    ) {
        let n = self.channels.len();
        for (what, v) in [
            ("reference", reference),
            ("feedforward_torque", feedforward_torque),
            ("load_torque", load_torque),
        ] {
            assert_eq!(
                v.len(),
                n,
                "HandServo::step: {what} has {} entries for {n} actuators",
                v.len()
            );
        }
        for a in 0..n {
            self.step_channel(a, reference[a], 0.0, feedforward_torque[a], load_torque[a]);
        }
        self.steps += 1;
    }

    /// One control step with all inputs (references with their velocities).
    ///
    /// # Panics
    /// If a vector's length is not the actuator count.
    pub fn step_with(&mut self, inputs: &ServoInputs) {
        let n = self.channels.len();
        for (what, v) in [
            ("reference", &inputs.reference),
            ("reference_velocity", &inputs.reference_velocity),
            ("feedforward_torque", &inputs.feedforward_torque),
            ("load_torque", &inputs.load_torque),
        ] {
            assert_eq!(
                v.len(),
                n,
                "HandServo::step_with: {what} has {} entries for {n} actuators",
                v.len()
            );
        }
        for a in 0..n {
            self.step_channel(
                a,
                inputs.reference[a],
                inputs.reference_velocity[a],
                inputs.feedforward_torque[a],
                inputs.load_torque[a],
            );
        }
        self.steps += 1;
    }

    fn step_channel(&mut self, a: usize, r: f64, wr: f64, ff: f64, load: f64) {
        let c = &mut self.channels[a];
        c.measured = c.sensor.read(c.state.angle_rad, &mut self.rng);
        c.output = c.controller.update(r, wr, c.measured, ff);
        let motor = c.integrator.motor();
        let (ke, res) = (motor.output_back_emf_constant(), motor.resistance());
        let mut v_sum = 0.0;
        for _ in 0..self.substeps {
            let v =
                c.driver
                    .terminal_voltage(c.output.command_v, ke * c.state.velocity_rad_per_s, res);
            c.integrator.substep(&mut c.state, v, load);
            v_sum += v;
        }
        c.terminal_voltage = v_sum / self.substeps as f64;
    }

    /// Number of actuators.
    pub fn actuator_count(&self) -> usize {
        self.channels.len()
    }
    /// Actuator names, in actuator order.
    pub fn actuator_names(&self) -> &[String] {
        &self.names
    }
    /// The control period, s.
    pub fn period_s(&self) -> f64 {
        self.period
    }
    /// Integration sub-steps per control period.
    pub fn substeps(&self) -> usize {
        self.substeps
    }
    /// Time since the last reset, s.
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.period
    }
    /// Control steps since the last reset.
    pub fn step_count(&self) -> u64 {
        self.steps
    }
    /// True actuator positions, rad.
    pub fn positions(&self) -> ActuatorVector {
        self.collect(|c| c.state.angle_rad)
    }
    /// Actuator velocities, rad/s.
    pub fn velocities(&self) -> ActuatorVector {
        self.collect(|c| c.state.velocity_rad_per_s)
    }
    /// Motor currents, A.
    pub fn currents(&self) -> ActuatorVector {
        self.collect(|c| c.state.current_a)
    }
    /// Terminal voltages of the last step (mean over its sub-steps), V.
    pub fn voltages(&self) -> ActuatorVector {
        self.collect(|c| c.terminal_voltage)
    }
    /// Voltages the controllers commanded at the last step (before the driver), V.
    pub fn command_voltages(&self) -> ActuatorVector {
        self.collect(|c| c.output.command_v)
    }
    /// The sensor readings of the last step, rad.
    pub fn measured_positions(&self) -> ActuatorVector {
        self.collect(|c| c.measured)
    }
    /// Joint positions through the coupling, rad.
    pub fn joint_positions(&self) -> JointVector {
        self.coupling.joint_positions(&self.positions())
    }
    /// The actuator load torques equivalent to joint torques `tau_q` (N m): `A^T tau_q`.
    pub fn load_from_joint_torques(&self, joint_torques: &JointVector) -> ActuatorVector {
        self.coupling.actuator_efforts(joint_torques)
    }
    /// The coupling `q = A u + c`.
    pub fn coupling(&self) -> &Coupling {
        &self.coupling
    }
    /// The motor of actuator `a`.
    pub fn motor(&self, a: usize) -> &DcMotor {
        self.channels[a].integrator.motor()
    }
    /// The controller of actuator `a`.
    pub fn controller(&self, a: usize) -> &JointController {
        &self.channels[a].controller
    }
    /// The sensor of actuator `a`.
    pub fn sensor(&self, a: usize) -> &AngleSensor {
        &self.channels[a].sensor
    }
    /// The driver of actuator `a`.
    pub fn driver(&self, a: usize) -> &Driver {
        &self.channels[a].driver
    }
    /// The last step's controller terms of actuator `a`.
    pub fn controller_output(&self, a: usize) -> ControllerOutput {
        self.channels[a].output
    }

    /// The servo stiffness that follows from the gains, per actuator and through the coupling.
    pub fn servo_stiffness(&self) -> ServoStiffness {
        ServoStiffness::new(
            self.collect(|c| c.controller.servo_stiffness()),
            self.collect(|c| c.controller.integral_time_constant()),
            self.collect(|c| c.controller.integral_torque_authority()),
            self.coupling.matrix(),
        )
    }

    fn collect(&self, f: impl Fn(&Channel) -> f64) -> ActuatorVector {
        ActuatorVector::from_vec(self.channels.iter().map(f).collect())
    }

    /// Runs `steps` control steps from the present state. Before each step `inputs(t, servo,
    /// buffer)` fills the step's inputs (the buffer keeps the previous step's values); the
    /// trace records the state before the first step and after every `record_every`-th step.
    pub fn simulate(
        &mut self,
        steps: usize,
        record_every: usize,
        mut inputs: impl FnMut(f64, &HandServo, &mut ServoInputs),
    ) -> Result<Trace, ControlError> {
        if record_every == 0 {
            return Err(ControlError::argument("record_every", "must be at least 1"));
        }
        let mut buf = ServoInputs::zeros(self.channels.len());
        let mut trace = Trace::new(self.names.clone(), steps / record_every + 1);
        for k in 0..steps {
            inputs(self.time_s(), self, &mut buf);
            if k == 0 {
                trace.record(self, &buf.reference, true);
            }
            self.step_with(&buf);
            if (k + 1) % record_every == 0 {
                trace.record(self, &buf.reference, false);
            }
        }
        Ok(trace)
    }

    /// Number of control steps in `duration_s` (rounded to the nearest step).
    pub fn steps_in(&self, duration_s: f64) -> Result<usize, ControlError> {
        if !(duration_s.is_finite() && duration_s >= 0.0) {
            return Err(ControlError::argument(
                "duration_s",
                format!("{duration_s} is not a non-negative time"),
            ));
        }
        Ok((duration_s / self.period).round() as usize)
    }

    /// Follows `trajectory` from its start (the servo is reset there): references and their
    /// velocities from the trajectory, the feed-forward `hold_feedforward` (N m) weighted by
    /// [`Trajectory::feedforward_weight`] (off until the squeeze, ramped in over it, full at
    /// hold), and the load torques `load(t, servo, buffer)` fills.
    pub fn follow(
        &mut self,
        trajectory: &Trajectory,
        hold_feedforward: &ActuatorVector,
        record_every: usize,
        mut load: impl FnMut(f64, &HandServo, &mut ActuatorVector),
    ) -> Result<Trace, ControlError> {
        self.check_len("hold_feedforward", hold_feedforward)?;
        if trajectory.actuator_count() != self.channels.len() {
            return Err(ControlError::argument(
                "trajectory",
                format!(
                    "{} actuators for {}",
                    trajectory.actuator_count(),
                    self.channels.len()
                ),
            ));
        }
        self.reset(&trajectory.start())?;
        let steps = self.steps_in(trajectory.duration_s())? + 1;
        let mut pos = ActuatorVector::zeros(self.channels.len());
        let mut vel = ActuatorVector::zeros(self.channels.len());
        self.simulate(steps, record_every, |t, servo, inputs| {
            trajectory.sample_into(t, &mut pos, &mut vel);
            inputs
                .reference
                .as_mut_slice()
                .copy_from_slice(pos.as_slice());
            inputs
                .reference_velocity
                .as_mut_slice()
                .copy_from_slice(vel.as_slice());
            let w = trajectory.feedforward_weight(t);
            for (f, h) in inputs
                .feedforward_torque
                .as_mut_slice()
                .iter_mut()
                .zip(hold_feedforward.as_slice())
            {
                *f = w * h;
            }
            load(t, servo, &mut inputs.load_torque);
        })
    }
}

/// A recorded quantity of a [`Trace`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Reference position, rad.
    Reference,
    /// Sensor reading, rad.
    Measured,
    /// True position, rad.
    Position,
    /// Velocity, rad/s.
    Velocity,
    /// Motor current, A.
    Current,
    /// Commanded voltage (before the driver), V.
    CommandVoltage,
    /// Terminal voltage, V.
    Voltage,
}

impl Quantity {
    /// All quantities, in storage order.
    pub const ALL: [Quantity; 7] = [
        Quantity::Reference,
        Quantity::Measured,
        Quantity::Position,
        Quantity::Velocity,
        Quantity::Current,
        Quantity::CommandVoltage,
        Quantity::Voltage,
    ];
    /// The SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Reference | Quantity::Measured | Quantity::Position => "rad",
            Quantity::Velocity => "rad/s",
            Quantity::Current => "A",
            Quantity::CommandVoltage | Quantity::Voltage => "V",
        }
    }
    /// A lower-case name (`position`, `current`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Reference => "reference",
            Quantity::Measured => "measured",
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Current => "current",
            Quantity::CommandVoltage => "command_voltage",
            Quantity::Voltage => "voltage",
        }
    }
    fn index(self) -> usize {
        self as usize
    }
}

/// Time series of every actuator's reference, reading, position, velocity, current and
/// voltages, in SI units (s, rad, rad/s, A, V).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trace {
    actuators: Vec<String>,
    time_s: Vec<f64>,
    /// `[quantity][actuator][sample]`.
    data: Vec<Vec<Vec<f64>>>,
}

impl Trace {
    fn new(actuators: Vec<String>, capacity: usize) -> Trace {
        let n = actuators.len();
        Trace {
            actuators,
            time_s: Vec::with_capacity(capacity),
            data: (0..Quantity::ALL.len())
                .map(|_| (0..n).map(|_| Vec::with_capacity(capacity)).collect())
                .collect(),
        }
    }

    fn record(&mut self, servo: &HandServo, reference: &ActuatorVector, initial: bool) {
        self.time_s.push(servo.time_s());
        for (a, c) in servo.channels.iter().enumerate() {
            let values = [
                reference[a],
                c.measured,
                c.state.angle_rad,
                c.state.velocity_rad_per_s,
                c.state.current_a,
                if initial { 0.0 } else { c.output.command_v },
                if initial { 0.0 } else { c.terminal_voltage },
            ];
            for (q, v) in values.into_iter().enumerate() {
                self.data[q][a].push(v);
            }
        }
    }

    /// Actuator names.
    pub fn actuators(&self) -> &[String] {
        &self.actuators
    }
    /// Sample times, s.
    pub fn time_s(&self) -> &[f64] {
        &self.time_s
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }
    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }
    /// The samples of `quantity` for actuator `a`.
    pub fn values(&self, quantity: Quantity, a: usize) -> &[f64] {
        &self.data[quantity.index()][a]
    }
    /// The series of `quantity` for actuator `a`, for plotting.
    pub fn series(&self, quantity: Quantity, a: usize) -> Series {
        Series {
            name: format!("{} {}", self.actuators[a], quantity.name()),
            unit: quantity.unit(),
            time_s: self.time_s.clone(),
            values: self.values(quantity, a).to_vec(),
        }
    }
    /// The motor current series of every actuator (A), for the current-trace figures.
    pub fn current_traces(&self) -> Vec<Series> {
        (0..self.actuators.len())
            .map(|a| self.series(Quantity::Current, a))
            .collect()
    }
    /// `quantity` for all actuators at sample `k`, as an actuator vector.
    pub fn sample(&self, quantity: Quantity, k: usize) -> ActuatorVector {
        ActuatorVector::from_vec(self.data[quantity.index()].iter().map(|s| s[k]).collect())
    }
    /// `quantity` as a matrix (actuators x samples).
    pub fn matrix(&self, quantity: Quantity) -> DMatrix<f64> {
        let d = &self.data[quantity.index()];
        DMatrix::from_fn(d.len(), self.len(), |a, k| d[a][k])
    }
}

/// One time series for a figure: `values[k]` (in `unit`) at `time_s[k]` (s).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Series {
    pub name: String,
    pub unit: &'static str,
    pub time_s: Vec<f64>,
    pub values: Vec<f64>,
}

impl Series {
    /// `(time, value)` pairs.
    pub fn points(&self) -> Vec<(f64, f64)> {
        self.time_s
            .iter()
            .copied()
            .zip(self.values.iter().copied())
            .collect()
    }
}
