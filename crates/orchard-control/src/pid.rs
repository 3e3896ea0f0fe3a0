//! The feed-forward PID of one actuator (paper section 5: "a feed-forward-based PID control
//! system"), run at the control rate on the sensor reading.
//!
//! ```text
//! V = Kp e + I + Kd (omega_ref - d) + V_ff,      e = r - y,
//! I_k = clamp(I_{k-1} + Ki T e_k, +-I_max)       (only while e_dead < |e_k| <= e_band and V
//!                                                 does not saturate in e's direction)
//! d_k = (T_f d_{k-1} + y_k - y_{k-1}) / (T_f + T)   (filtered derivative of the reading)
//! V_ff = R tau_ff / k_t_out + R I0 sign(tau_ff) + k_e_out omega_ref
//! ```
//! `r` is the reference (rad, actuator output), `y` the sensor reading, `omega_ref` the
//! reference velocity, `T` the control period. The derivative acts on the reading (no kick on
//! a reference step) plus the reference velocity, i.e. on `de/dt` along a smooth trajectory.
//! The feed-forward `V_ff` is the voltage that holds the torque `tau_ff` the grasp analysis
//! expects at standstill (the current `tau_ff / k_t_out`), plus the no-load current in the
//! torque's direction (optional, `friction_compensation`) and the back-EMF of the reference
//! velocity (optional, `back_emf_compensation`). Anti-windup: conditional integration (no
//! integration while saturated, nor outside the band `e_band` = `integral_band_rad`, so a
//! large move does not wind the integral up) plus the clamp `I_max` (`integral_limit_v`). The
//! integral's job is the friction band: with Coulomb friction `F_c` the proportional action
//! alone leaves the output stuck anywhere within `R F_c / (k_t_out Kp)` of the reference.
//!
//! **Deadband** `e_dead` = `integral_deadband_rad` (0: none): the integral holds while the
//! reading is within it of the reference. Without it a held output that friction has stopped
//! off the reference hunts: the reading (quantised, noisy) never equals the reference, the
//! integral ramps the voltage until the output breaks away, it sticks again on the other side,
//! and the holding current wanders through the whole friction band (+-`I0`) every few seconds
//! with no motion to show for it. With `e_dead` near the friction band the steady-state error is
//! the proportional one (within `e_dead` plus half an LSB) and a stopped output's current stays
//! where the load put it.
//!
//! **Servo stiffness**: at standstill (no back-EMF) the proportional action gives the output
//! torque `k_t_out Kp e / R` (driver gain 1 below saturation), so
//! `k = dtau/dtheta = Kp k_t_out / R` (N m/rad at the actuator output). The integral makes the
//! static stiffness unbounded while `|I| < I_max`; it removes a load-induced error with the time
//! constant `Kp / Ki` (slow against the closed loop) and can add at most `k_t_out I_max / R` of
//! torque. [`JointController::servo_stiffness`] reports the proportional stiffness, the
//! stiffness during a move and against loads beyond the integral's authority.

use crate::driver::Driver;
use crate::motor::DcMotor;
use crate::params::PidParams;

/// The terms of one controller update, V.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerOutput {
    /// The voltage asked of the driver (before saturation), V.
    pub command_v: f64,
    pub proportional_v: f64,
    pub integral_v: f64,
    pub derivative_v: f64,
    pub feedforward_v: f64,
}

/// One actuator's feed-forward PID with its state.
#[derive(Clone, Debug, PartialEq)]
pub struct JointController {
    gains: PidParams,
    period: f64,
    resistance: f64,
    torque_constant_out: f64,
    back_emf_out: f64,
    no_load_current: f64,
    supply_voltage: f64,
    integral: f64,
    derivative: f64,
    previous: Option<f64>,
}

impl JointController {
    /// A controller at `period_s` for `motor` through `driver`.
    pub fn new(gains: &PidParams, motor: &DcMotor, driver: &Driver, period_s: f64) -> Self {
        JointController {
            gains: gains.clone(),
            period: period_s,
            resistance: motor.resistance(),
            torque_constant_out: motor.output_torque_constant(),
            back_emf_out: motor.output_back_emf_constant(),
            no_load_current: motor.no_load_current(),
            supply_voltage: driver.supply_voltage(),
            integral: 0.0,
            derivative: 0.0,
            previous: None,
        }
    }

    /// The gains.
    pub fn gains(&self) -> &PidParams {
        &self.gains
    }

    /// The control period, s.
    pub fn period_s(&self) -> f64 {
        self.period
    }

    /// Clears the integral and restarts the derivative filter from `measurement` (rad).
    pub fn reset(&mut self, measurement: f64) {
        self.integral = 0.0;
        self.derivative = 0.0;
        self.previous = Some(measurement);
    }

    /// The integral term's present value, V.
    pub fn integral_v(&self) -> f64 {
        self.integral
    }

    /// The feed-forward voltage for the torque `torque` (N m, output) at the reference
    /// velocity `reference_velocity` (rad/s).
    pub fn feedforward_voltage(&self, torque: f64, reference_velocity: f64) -> f64 {
        let mut v = self.resistance * torque / self.torque_constant_out;
        if self.gains.friction_compensation && torque != 0.0 {
            v += self.resistance * self.no_load_current * torque.signum();
        }
        if self.gains.back_emf_compensation {
            v += self.back_emf_out * reference_velocity;
        }
        v
    }

    /// One update with the reference (rad), its velocity (rad/s), the sensor reading (rad) and
    /// the feed-forward torque (N m).
    pub fn update(
        &mut self,
        reference: f64,
        reference_velocity: f64,
        measured: f64,
        feedforward_torque: f64,
    ) -> ControllerOutput {
        let g = &self.gains;
        let t = self.period;
        let e = reference - measured;
        if let Some(prev) = self.previous {
            let tf = g.derivative_filter_s;
            self.derivative = (tf * self.derivative + (measured - prev)) / (tf + t);
        }
        self.previous = Some(measured);
        let p = g.kp_v_per_rad * e;
        let d = g.kd_v_s_per_rad * (reference_velocity - self.derivative);
        let ff = self.feedforward_voltage(feedforward_torque, reference_velocity);
        let lim = g.integral_limit_v;
        let candidate = (self.integral + g.ki_v_per_rad_s * t * e).clamp(-lim, lim);
        let unsaturated = p + candidate + d + ff;
        let winding_up = unsaturated.abs() > self.supply_voltage && unsaturated * e > 0.0;
        if !winding_up && e.abs() <= g.integral_band_rad && e.abs() > g.integral_deadband_rad {
            self.integral = candidate;
        }
        let i = self.integral;
        ControllerOutput {
            command_v: p + i + d + ff,
            proportional_v: p,
            integral_v: i,
            derivative_v: d,
            feedforward_v: ff,
        }
    }

    /// The proportional servo stiffness at the actuator output, `Kp k_t_out / R`, N m/rad
    /// (below driver saturation; see the module docs for the integral's effect).
    pub fn servo_stiffness(&self) -> f64 {
        self.gains.kp_v_per_rad * self.torque_constant_out / self.resistance
    }

    /// The integral's time constant `Kp / Ki`, s (infinite without integral action).
    pub fn integral_time_constant(&self) -> f64 {
        if self.gains.ki_v_per_rad_s > 0.0 {
            self.gains.kp_v_per_rad / self.gains.ki_v_per_rad_s
        } else {
            f64::INFINITY
        }
    }

    /// The most torque the integral can add, `k_t_out I_max / R`, N m (0 without integral).
    pub fn integral_torque_authority(&self) -> f64 {
        if self.gains.ki_v_per_rad_s > 0.0 {
            self.torque_constant_out * self.gains.integral_limit_v / self.resistance
        } else {
            0.0
        }
    }
}
