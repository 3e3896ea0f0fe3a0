//! The control parameter file (`data/control.toml`), format version 1, and its SI form
//! [`ControlParams`].
//!
//! The file holds what the hand model does not: the motors' electrical and gearbox data beyond
//! the model's gear ratio, output torque constant, stall torque and stall current; the driver;
//! the angle sensors; the PID gains. It is laid out so that it can become the model file's
//! `[control]` table unchanged: motor types are keyed like the model's `[motors.*]`, and
//! `[actuators.<name>]` tables override the defaults for one of the model's actuators. The unit
//! is in every numeric field's name; the loader converts to SI. Unknown fields are rejected,
//! every number must be finite (except `integral_band_deg`, where `inf` means "always
//! integrate"), and every error names the file and the field (with the line when it is known).
//!
//! # Layout
//!
//! ```toml
//! format = "orchard-hand-control"   # required, exactly this
//! format_version = 1                # required
//! control_rate_hz = 1000.0          # PID rate
//! electrical_substeps = 10          # integration sub-steps per control period
//! default_motor = "n20"             # motor type of actuators without an override
//! consistency_tolerance = 0.05      # relative tolerance of the checks against the model
//!
//! [motors.n20]                      # one table per motor type
//! rated_voltage_v = 6.0             # voltage of the data-sheet stall and no-load values
//! resistance_ohm = 12.0             # armature resistance R
//! inductance_h = 1.0e-3             # armature inductance L (0: current follows the voltage)
//! no_load_current_a = 0.04          # I0, taken as Coulomb friction
//! no_load_speed_rpm = 70.0          # output shaft, at the rated voltage
//! rotor_inertia_kg_m2 = 1.5e-8      # motor side
//!
//! [driver]
//! supply_voltage_v = 6.0            # the command saturates at +-supply
//! current_limit_a = 0.8             # optional
//!
//! [sensor]
//! electrical_range_deg = 333.3      # angle spanned by the ADC's full scale
//! adc_bits = 10                     # quantisation: range / 2^bits
//! noise_std_deg = 0.1               # Gaussian, before the ADC
//! offset_deg = 0.0                  # added to the true angle
//! samples_per_reading = 16          # ADC conversions averaged per reading (optional, default 1)
//!
//! [pid]
//! kp_v_per_rad = 40.0
//! ki_v_per_rad_s = 160.0
//! kd_v_s_per_rad = 0.5
//! derivative_filter_s = 0.01        # time constant of the derivative's first-order filter (0: none)
//! integral_limit_v = 1.0            # the integral term is clamped to +-this
//! integral_band_deg = 1.5           # integrate only while |e| <= this (inf: always)
//! integral_deadband_deg = 0.67      # ...and |e| > this (optional, default 0: no deadband)
//! back_emf_compensation = true      # add k_e_out * omega_ref
//! friction_compensation = true      # add R I0 sign(tau_ff) to the torque feed-forward
//!
//! [load]
//! inertia_kg_m2 = 1.0e-4            # optional; default: estimated from the model's link masses
//!
//! [actuators.index_ring_swing]      # optional overrides, any of the fields above
//! motor = "n20"
//! pid = { kd_v_s_per_rad = 1.2 }
//! sensor = { noise_std_deg = 0.2 }
//! load = { inertia_kg_m2 = 4.0e-4 }
//! ```
//!
//! Overrides are resolved when the file is read: each entry of [`ControlParams::actuators`] is a
//! complete copy of the defaults with its overrides applied (editing
//! [`ControlParams::defaults`] afterwards does not change them). Whether the names in
//! `[actuators.*]` exist, and whether the motor data agree with the model's, is checked by
//! [`crate::HandServo::new`], which has the model.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::error::ControlError;

/// The value of the required `format` key.
pub const FORMAT_NAME: &str = "orchard-hand-control";
/// The format version this loader reads.
pub const FORMAT_VERSION: u32 = 1;

/// The text of the shipped control file `data/control.toml`.
pub const CONTROL_TOML: &str = include_str!("../../../data/control.toml");

const RPM: f64 = std::f64::consts::PI / 30.0;

// ---------------------------------------------------------------------------------------------
// SI parameters.

/// Data of one motor type beyond the model's (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct MotorParams {
    /// Voltage of the data-sheet stall and no-load values, V.
    pub rated_voltage_v: f64,
    /// Armature resistance R, ohm.
    pub resistance_ohm: f64,
    /// Armature inductance L, H (0: the current follows the voltage instantly).
    pub inductance_h: f64,
    /// No-load current I0, A: the Coulomb friction (motor and gearbox) in current units.
    pub no_load_current_a: f64,
    /// Output-shaft no-load speed at the rated voltage, rad/s.
    pub no_load_speed_rad_per_s: f64,
    /// Rotor inertia, motor side, kg m^2.
    pub rotor_inertia_kg_m2: f64,
}

/// The motor driver (L9110S class), PWM averaged over the control period (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct DriverParams {
    /// Supply voltage, V: the applied voltage saturates at `+-supply_voltage_v`.
    pub supply_voltage_v: f64,
    /// Optional current limit, A.
    pub current_limit_a: Option<f64>,
}

/// The joint angle sensor (RDC501 class) and its ADC (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct SensorParams {
    /// Angle spanned by the ADC's full scale, rad; readings saturate at `+-range / 2`.
    pub electrical_range_rad: f64,
    /// ADC resolution; `None` for an ideal (unquantised) reading.
    pub adc_bits: Option<u32>,
    /// Standard deviation of the Gaussian noise added before the ADC, rad.
    pub noise_std_rad: f64,
    /// Offset added to the true angle, rad.
    pub offset_rad: f64,
    /// ADC conversions averaged into one reading (each with its own noise, quantised on its
    /// own), at least 1.
    pub samples_per_reading: u32,
}

/// The feed-forward PID of one actuator (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct PidParams {
    /// Proportional gain, V/rad.
    pub kp_v_per_rad: f64,
    /// Integral gain, V/(rad s).
    pub ki_v_per_rad_s: f64,
    /// Derivative gain, V s/rad.
    pub kd_v_s_per_rad: f64,
    /// Time constant of the derivative's first-order filter, s (0: a plain backward difference).
    pub derivative_filter_s: f64,
    /// The integral term is clamped to `+-integral_limit_v`, V.
    pub integral_limit_v: f64,
    /// The error is integrated only while `|e| <= integral_band_rad` (integral separation:
    /// no wind-up during large moves); `f64::INFINITY` integrates always.
    pub integral_band_rad: f64,
    /// ...and only while `|e| > integral_deadband_rad` (0: no deadband): the integral holds
    /// while the reading is this close to the reference (see [`crate::pid`]).
    pub integral_deadband_rad: f64,
    /// Add the back-EMF of the reference velocity, `k_e_out * omega_ref`.
    pub back_emf_compensation: bool,
    /// Add `R I0 sign(tau_ff)` to the torque feed-forward's voltage.
    pub friction_compensation: bool,
}

/// Everything one actuator's servo needs beyond the hand model.
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorParams {
    /// The motor type, a key of [`ControlParams::motors`].
    pub motor: String,
    pub driver: DriverParams,
    pub sensor: SensorParams,
    pub pid: PidParams,
    /// Load inertia at the actuator output, kg m^2; `None`: estimated from the model's links.
    pub load_inertia_kg_m2: Option<f64>,
}

/// The control parameters of a hand, in SI units. Read with [`ControlParams::from_toml_str`],
/// [`ControlParams::load`] or [`ControlParams::builtin`]; fields may be edited afterwards
/// (e.g. in tests) and are checked again by [`ControlParams::validate`] and
/// [`crate::HandServo::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct ControlParams {
    /// Where the parameters came from, for messages.
    pub source_name: String,
    /// PID rate, Hz.
    pub control_rate_hz: f64,
    /// Integration sub-steps per control period.
    pub electrical_substeps: usize,
    /// Relative tolerance of the checks against the model's motor data.
    pub consistency_tolerance: f64,
    /// Motor types by name.
    pub motors: BTreeMap<String, MotorParams>,
    /// The parameters of every actuator without an entry in `actuators`.
    pub defaults: ActuatorParams,
    /// Complete parameters of the actuators with overrides, by actuator name.
    pub actuators: BTreeMap<String, ActuatorParams>,
    /// The file text, to find the line of a field in messages.
    text: Option<String>,
}

impl ControlParams {
    /// The shipped `data/control.toml`.
    ///
    /// # Panics
    /// Only if the shipped file is broken, which the crate's tests rule out.
    pub fn builtin() -> ControlParams {
        ControlParams::from_toml_str(CONTROL_TOML, "<builtin data/control.toml>")
            .unwrap_or_else(|e| panic!("the shipped data/control.toml is broken: {e}"))
    }

    /// Reads and checks a control file.
    pub fn load(path: &std::path::Path) -> Result<ControlParams, ControlError> {
        let text = std::fs::read_to_string(path).map_err(|e| ControlError::Io {
            source_name: path.display().to_string(),
            message: e.to_string(),
        })?;
        ControlParams::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses a control file's text; `source_name` names it in messages. Errors:
    /// [`ControlError::Syntax`] for malformed TOML, missing, unknown or mistyped fields (with the
    /// line), [`ControlError::Invalid`] for values out of range and unknown motor types.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<ControlParams, ControlError> {
        let spec: FileSpec =
            toml::from_str(text).map_err(|e| syntax_error(source_name, text, &e))?;
        let loc = Locator {
            src: source_name,
            text: Some(text),
        };
        if spec.format != FORMAT_NAME {
            return Err(loc.invalid(
                "",
                "format",
                format!("expected \"{FORMAT_NAME}\", found \"{}\"", spec.format),
            ));
        }
        if spec.format_version != FORMAT_VERSION {
            return Err(loc.invalid(
                "",
                "format_version",
                format!(
                    "this loader reads version {FORMAT_VERSION}, the file is version {}",
                    spec.format_version
                ),
            ));
        }
        let motors = spec
            .motors
            .iter()
            .map(|(name, m)| {
                (
                    name.clone(),
                    MotorParams {
                        rated_voltage_v: m.rated_voltage_v,
                        resistance_ohm: m.resistance_ohm,
                        inductance_h: m.inductance_h,
                        no_load_current_a: m.no_load_current_a,
                        no_load_speed_rad_per_s: m.no_load_speed_rpm * RPM,
                        rotor_inertia_kg_m2: m.rotor_inertia_kg_m2,
                    },
                )
            })
            .collect();
        let defaults = ActuatorParams {
            motor: spec.default_motor.clone(),
            driver: spec.driver.to_si(),
            sensor: spec.sensor.to_si(),
            pid: spec.pid.to_si(),
            load_inertia_kg_m2: spec.load.inertia_kg_m2,
        };
        let mut actuators = BTreeMap::new();
        for (name, ov) in &spec.actuators {
            let at = |section: &str| format!("actuators.{name}.{section}");
            let driver: DriverSpec = merged(&spec.driver, ov.driver.as_ref())
                .map_err(|m| loc.syntax(&at("driver"), m))?;
            let sensor: SensorSpec = merged(&spec.sensor, ov.sensor.as_ref())
                .map_err(|m| loc.syntax(&at("sensor"), m))?;
            let pid: PidSpec =
                merged(&spec.pid, ov.pid.as_ref()).map_err(|m| loc.syntax(&at("pid"), m))?;
            let load: LoadSpec =
                merged(&spec.load, ov.load.as_ref()).map_err(|m| loc.syntax(&at("load"), m))?;
            actuators.insert(
                name.clone(),
                ActuatorParams {
                    motor: ov
                        .motor
                        .clone()
                        .unwrap_or_else(|| spec.default_motor.clone()),
                    driver: driver.to_si(),
                    sensor: sensor.to_si(),
                    pid: pid.to_si(),
                    load_inertia_kg_m2: load.inertia_kg_m2,
                },
            );
        }
        let params = ControlParams {
            source_name: source_name.to_string(),
            control_rate_hz: spec.control_rate_hz,
            electrical_substeps: spec.electrical_substeps as usize,
            consistency_tolerance: spec.consistency_tolerance,
            motors,
            defaults,
            actuators,
            text: Some(text.to_string()),
        };
        params.validate()?;
        Ok(params)
    }

    /// The parameters of the actuator `name` (its override entry, else the defaults).
    pub fn for_actuator(&self, name: &str) -> &ActuatorParams {
        self.actuators.get(name).unwrap_or(&self.defaults)
    }

    /// Checks every value's range and that every motor type named exists. Errors name the
    /// field (`motors.n20.resistance_ohm`, `actuators.thumb_mcp.pid.kp_v_per_rad`).
    pub fn validate(&self) -> Result<(), ControlError> {
        let loc = self.locator();
        positive(&loc, "", "control_rate_hz", self.control_rate_hz)?;
        if self.electrical_substeps == 0 || self.electrical_substeps > 10_000 {
            return Err(loc.invalid(
                "",
                "electrical_substeps",
                format!("{} is not in 1..=10000", self.electrical_substeps),
            ));
        }
        let tol = self.consistency_tolerance;
        if !(tol.is_finite() && tol > 0.0 && tol < 1.0) {
            return Err(loc.invalid(
                "",
                "consistency_tolerance",
                format!("{tol} is not in (0, 1)"),
            ));
        }
        if self.motors.is_empty() {
            return Err(loc.invalid("", "motors", "no motor type is defined"));
        }
        for (name, m) in &self.motors {
            let t = format!("motors.{name}");
            positive(&loc, &t, "rated_voltage_v", m.rated_voltage_v)?;
            positive(&loc, &t, "resistance_ohm", m.resistance_ohm)?;
            non_negative(&loc, &t, "inductance_h", m.inductance_h)?;
            non_negative(&loc, &t, "no_load_current_a", m.no_load_current_a)?;
            positive(&loc, &t, "no_load_speed_rpm", m.no_load_speed_rad_per_s)?;
            positive(&loc, &t, "rotor_inertia_kg_m2", m.rotor_inertia_kg_m2)?;
            if m.resistance_ohm * m.no_load_current_a >= m.rated_voltage_v {
                return Err(loc.invalid(
                    &t,
                    "no_load_current_a",
                    format!(
                        "R I0 = {:.3} V is not below the rated voltage {} V: the motor could not turn",
                        m.resistance_ohm * m.no_load_current_a,
                        m.rated_voltage_v
                    ),
                ));
            }
        }
        self.validate_actuator(&loc, "", &self.defaults)?;
        for (name, a) in &self.actuators {
            self.validate_actuator(&loc, &format!("actuators.{name}"), a)?;
        }
        Ok(())
    }

    fn validate_actuator(
        &self,
        loc: &Locator,
        prefix: &str,
        a: &ActuatorParams,
    ) -> Result<(), ControlError> {
        let sub = |s: &str| {
            if prefix.is_empty() {
                s.to_string()
            } else {
                format!("{prefix}.{s}")
            }
        };
        if !self.motors.contains_key(&a.motor) {
            let field = if prefix.is_empty() {
                ("", "default_motor")
            } else {
                (prefix, "motor")
            };
            return Err(loc.invalid(
                field.0,
                field.1,
                format!(
                    "unknown motor type '{}' (defined: {})",
                    a.motor,
                    self.motors.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            ));
        }
        let d = sub("driver");
        positive(loc, &d, "supply_voltage_v", a.driver.supply_voltage_v)?;
        if let Some(i) = a.driver.current_limit_a {
            positive(loc, &d, "current_limit_a", i)?;
        }
        let s = sub("sensor");
        let r = a.sensor.electrical_range_rad;
        positive(loc, &s, "electrical_range_deg", r)?;
        if r > std::f64::consts::TAU + 1e-12 {
            return Err(loc.invalid(
                &s,
                "electrical_range_deg",
                format!("{:.1} deg is more than one turn", r.to_degrees()),
            ));
        }
        if let Some(bits) = a.sensor.adc_bits {
            if !(1..=24).contains(&bits) {
                return Err(loc.invalid(&s, "adc_bits", format!("{bits} is not in 1..=24")));
            }
        }
        non_negative(loc, &s, "noise_std_deg", a.sensor.noise_std_rad)?;
        if !(1..=MAX_SAMPLES_PER_READING).contains(&a.sensor.samples_per_reading) {
            return Err(loc.invalid(
                &s,
                "samples_per_reading",
                format!(
                    "{} is not in 1..={MAX_SAMPLES_PER_READING}",
                    a.sensor.samples_per_reading
                ),
            ));
        }
        finite(loc, &s, "offset_deg", a.sensor.offset_rad)?;
        let p = sub("pid");
        non_negative(loc, &p, "kp_v_per_rad", a.pid.kp_v_per_rad)?;
        non_negative(loc, &p, "ki_v_per_rad_s", a.pid.ki_v_per_rad_s)?;
        non_negative(loc, &p, "kd_v_s_per_rad", a.pid.kd_v_s_per_rad)?;
        non_negative(loc, &p, "derivative_filter_s", a.pid.derivative_filter_s)?;
        non_negative(loc, &p, "integral_limit_v", a.pid.integral_limit_v)?;
        if a.pid.integral_band_rad.is_nan() || a.pid.integral_band_rad <= 0.0 {
            return Err(loc.invalid(
                &p,
                "integral_band_deg",
                format!(
                    "{} deg must be positive (inf: always integrate)",
                    a.pid.integral_band_rad.to_degrees()
                ),
            ));
        }
        non_negative(
            loc,
            &p,
            "integral_deadband_deg",
            a.pid.integral_deadband_rad,
        )?;
        if a.pid.integral_deadband_rad >= a.pid.integral_band_rad {
            return Err(loc.invalid(
                &p,
                "integral_deadband_deg",
                format!(
                    "{} deg must be below integral_band_deg ({} deg), or the integral never acts",
                    a.pid.integral_deadband_rad.to_degrees(),
                    a.pid.integral_band_rad.to_degrees()
                ),
            ));
        }
        if let Some(j) = a.load_inertia_kg_m2 {
            non_negative(loc, &sub("load"), "inertia_kg_m2", j)?;
        }
        Ok(())
    }

    /// The control period, s.
    pub fn period_s(&self) -> f64 {
        1.0 / self.control_rate_hz
    }

    pub(crate) fn locator(&self) -> Locator<'_> {
        Locator {
            src: &self.source_name,
            text: self.text.as_deref(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Field location for messages.

/// Names a field as `table.field`, with the line when the file text is known.
pub(crate) struct Locator<'a> {
    pub(crate) src: &'a str,
    text: Option<&'a str>,
}

impl Locator<'_> {
    /// `table.field (line N)`. The line is the first line after the `[table]` header (or, for
    /// an inline table `actuators.x.pid`, after `[actuators.x]`) that sets `field`.
    pub(crate) fn element(&self, table: &str, field: &str) -> String {
        let path = if table.is_empty() {
            field.to_string()
        } else if field.is_empty() {
            table.to_string()
        } else {
            format!("{table}.{field}")
        };
        match self.text.and_then(|t| find_line(t, table, field)) {
            Some(line) => format!("{path} (line {line})"),
            None => path,
        }
    }
    pub(crate) fn invalid(
        &self,
        table: &str,
        field: &str,
        message: impl Into<String>,
    ) -> ControlError {
        ControlError::invalid(self.src, self.element(table, field), message)
    }
    fn syntax(&self, table: &str, message: impl Into<String>) -> ControlError {
        ControlError::Syntax {
            source_name: self.src.to_string(),
            element: self.element(table, ""),
            message: message.into(),
        }
    }
}

fn find_line(text: &str, table: &str, field: &str) -> Option<usize> {
    let lines: Vec<&str> = text.lines().collect();
    let header_of = |l: &str| -> Option<String> {
        let t = l.trim();
        t.starts_with('[')
            .then(|| t.trim_matches(|c| c == '[' || c == ']').trim().to_string())
    };
    // The table's own header, or its parent's for an inline table (`actuators.x.pid`).
    let mut candidates = vec![table.to_string()];
    if let Some((parent, _)) = table.rsplit_once('.') {
        candidates.push(parent.to_string());
    }
    let sets = |l: &str, key: &str| {
        let t = l.trim_start();
        t.strip_prefix(key)
            .is_some_and(|r| r.trim_start().starts_with('='))
            || t.contains(&format!(" {key} ="))
            || t.contains(&format!("{{{key} ="))
    };
    for cand in candidates {
        let start = if cand.is_empty() {
            Some(0)
        } else {
            lines
                .iter()
                .position(|l| header_of(l).as_deref() == Some(cand.as_str()))
        };
        let Some(start) = start else { continue };
        if field.is_empty() {
            return Some(start + 1);
        }
        let body_start = if cand.is_empty() { 0 } else { start + 1 };
        for (i, l) in lines.iter().enumerate().skip(body_start) {
            if header_of(l).is_some() {
                break;
            }
            if l.trim_start().starts_with('#') {
                continue;
            }
            if sets(l, field) {
                return Some(i + 1);
            }
        }
    }
    None
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

fn syntax_error(src: &str, text: &str, e: &toml::de::Error) -> ControlError {
    let msg = e.message().trim().to_string();
    let element = match e.span() {
        Some(span) => {
            let (line, col) = line_col(text, span.start);
            // The enclosing [table] header, if any.
            let header = text
                .lines()
                .take(line)
                .filter(|l| l.trim_start().starts_with('['))
                .last()
                .map(|l| l.trim().trim_matches(|c| c == '[' || c == ']').to_string());
            match header {
                Some(h) => format!("[{h}] (line {line}, column {col})"),
                None => format!("line {line}, column {col}"),
            }
        }
        None => "unknown line".to_string(),
    };
    ControlError::Syntax {
        source_name: src.to_string(),
        element,
        message: msg,
    }
}

fn finite(loc: &Locator, table: &str, field: &str, v: f64) -> Result<(), ControlError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(loc.invalid(table, field, format!("{v} is not a finite number")))
    }
}

fn positive(loc: &Locator, table: &str, field: &str, v: f64) -> Result<(), ControlError> {
    finite(loc, table, field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(loc.invalid(table, field, format!("{v} must be positive")))
    }
}

fn non_negative(loc: &Locator, table: &str, field: &str, v: f64) -> Result<(), ControlError> {
    finite(loc, table, field, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(loc.invalid(table, field, format!("{v} must not be negative")))
    }
}

// ---------------------------------------------------------------------------------------------
// The file's schema (serde), in file units.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    format: String,
    format_version: u32,
    control_rate_hz: f64,
    electrical_substeps: u32,
    default_motor: String,
    consistency_tolerance: f64,
    motors: BTreeMap<String, MotorSpec>,
    driver: DriverSpec,
    sensor: SensorSpec,
    pid: PidSpec,
    #[serde(default)]
    load: LoadSpec,
    #[serde(default)]
    actuators: BTreeMap<String, ActuatorSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MotorSpec {
    rated_voltage_v: f64,
    resistance_ohm: f64,
    inductance_h: f64,
    no_load_current_a: f64,
    no_load_speed_rpm: f64,
    rotor_inertia_kg_m2: f64,
}

#[derive(Deserialize, serde::Serialize, Clone)]
#[serde(deny_unknown_fields)]
struct DriverSpec {
    supply_voltage_v: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    current_limit_a: Option<f64>,
}

impl DriverSpec {
    fn to_si(&self) -> DriverParams {
        DriverParams {
            supply_voltage_v: self.supply_voltage_v,
            current_limit_a: self.current_limit_a,
        }
    }
}

#[derive(Deserialize, serde::Serialize, Clone)]
#[serde(deny_unknown_fields)]
struct SensorSpec {
    electrical_range_deg: f64,
    adc_bits: u32,
    noise_std_deg: f64,
    offset_deg: f64,
    #[serde(default = "one_sample")]
    samples_per_reading: u32,
}

fn one_sample() -> u32 {
    1
}

/// The most ADC conversions one reading may average (a bound on the work per control step).
pub const MAX_SAMPLES_PER_READING: u32 = 1024;

impl SensorSpec {
    fn to_si(&self) -> SensorParams {
        SensorParams {
            electrical_range_rad: self.electrical_range_deg.to_radians(),
            adc_bits: Some(self.adc_bits),
            noise_std_rad: self.noise_std_deg.to_radians(),
            offset_rad: self.offset_deg.to_radians(),
            samples_per_reading: self.samples_per_reading,
        }
    }
}

#[derive(Deserialize, serde::Serialize, Clone)]
#[serde(deny_unknown_fields)]
struct PidSpec {
    kp_v_per_rad: f64,
    ki_v_per_rad_s: f64,
    kd_v_s_per_rad: f64,
    derivative_filter_s: f64,
    integral_limit_v: f64,
    integral_band_deg: f64,
    #[serde(default)]
    integral_deadband_deg: f64,
    back_emf_compensation: bool,
    friction_compensation: bool,
}

impl PidSpec {
    fn to_si(&self) -> PidParams {
        PidParams {
            kp_v_per_rad: self.kp_v_per_rad,
            ki_v_per_rad_s: self.ki_v_per_rad_s,
            kd_v_s_per_rad: self.kd_v_s_per_rad,
            derivative_filter_s: self.derivative_filter_s,
            integral_limit_v: self.integral_limit_v,
            integral_band_rad: self.integral_band_deg.to_radians(),
            integral_deadband_rad: self.integral_deadband_deg.to_radians(),
            back_emf_compensation: self.back_emf_compensation,
            friction_compensation: self.friction_compensation,
        }
    }
}

#[derive(Deserialize, serde::Serialize, Clone, Default)]
#[serde(deny_unknown_fields)]
struct LoadSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    inertia_kg_m2: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ActuatorSpec {
    motor: Option<String>,
    driver: Option<toml::Table>,
    sensor: Option<toml::Table>,
    pid: Option<toml::Table>,
    load: Option<toml::Table>,
}

/// The default section with the override's keys laid over it, read back as a full section
/// (so an unknown or mistyped override key is reported like one in the default section).
fn merged<T>(default: &T, over: Option<&toml::Table>) -> Result<T, String>
where
    T: serde::Serialize + serde::de::DeserializeOwned + Clone,
{
    let Some(over) = over else {
        return Ok(default.clone());
    };
    let mut table = toml::Table::try_from(default).map_err(|e| e.to_string())?;
    for (k, v) in over {
        table.insert(k.clone(), v.clone());
    }
    toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| e.message().trim().to_string())
}
