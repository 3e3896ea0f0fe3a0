//! The control file: the shipped file loads and agrees with the built-in model; bad files give
//! errors that name the field.

mod common;

use orchard_control::{ControlError, ControlParams, HandServo, CONTROL_TOML};

fn parse(text: &str) -> Result<ControlParams, ControlError> {
    ControlParams::from_toml_str(text, "control.toml")
}

fn servo_error(text: &str) -> String {
    let p = parse(text).expect("parses");
    HandServo::new(&common::hand(), &p, 0)
        .expect_err("must be rejected")
        .to_string()
}

#[test]
fn shipped_control_file_agrees_with_the_builtin_model() {
    let model = common::hand();
    let params = common::params();
    let servo = HandServo::new(&model, &params, 0).expect("builtin files agree");
    assert_eq!(servo.actuator_count(), 14);
    for (a, act) in model.actuators().iter().enumerate() {
        let m = servo.motor(a);
        // The model's gear data are used as they are.
        assert_eq!(m.gear_ratio(), act.gear_ratio.unwrap());
        assert_eq!(m.output_torque_constant(), act.torque_constant.unwrap());
        // eta N k_t = k_t_out and k_e = k_t (SI): the derived constants are consistent.
        let kt = m.motor_torque_constant();
        assert!(
            (m.efficiency() * m.gear_ratio() * kt - act.torque_constant.unwrap()).abs() < 1e-12
        );
        assert!((m.motor_back_emf_constant() - kt).abs() < 1e-12 * kt.max(1.0));
        assert!(m.efficiency() > 0.0 && m.efficiency() <= 1.0);
        // Stall at the rated voltage: the model's stall torque and stall current.
        let stall = m.stall_torque(m.rated_voltage());
        assert!((stall - act.stall_torque.unwrap()).abs() <= 0.05 * act.stall_torque.unwrap());
        assert!(
            (m.rated_voltage() / m.resistance() - act.current_limit.unwrap()).abs()
                <= 0.05 * act.current_limit.unwrap()
        );
        // The data-sheet no-load speed (70 rpm) is reproduced by the derived constants.
        let nl = m.no_load_speed(m.rated_voltage());
        assert!((nl - 70.0 * std::f64::consts::PI / 30.0).abs() < 1e-9);
    }
}

#[test]
fn unknown_field_is_a_syntax_error_naming_the_field_and_its_line() {
    let text = CONTROL_TOML.replace("inductance_h = ", "inductance_mh = ");
    let err = parse(&text).unwrap_err();
    let line = text
        .lines()
        .position(|l| l.starts_with("inductance_mh"))
        .unwrap()
        + 1;
    match &err {
        ControlError::Syntax {
            element, message, ..
        } => {
            assert!(message.contains("inductance_mh"), "{err}");
            assert!(element.contains("motors.n20"), "{err}");
            assert!(element.contains(&format!("line {line}")), "{err}");
        }
        other => panic!("expected a syntax error, got {other:?}"),
    }
}

#[test]
fn negative_resistance_is_rejected_naming_the_field_and_its_line() {
    let text = CONTROL_TOML.replace("resistance_ohm = 12.0", "resistance_ohm = -12.0");
    let err = parse(&text).unwrap_err();
    let line = text
        .lines()
        .position(|l| l.starts_with("resistance_ohm"))
        .unwrap()
        + 1;
    let msg = err.to_string();
    assert!(matches!(err, ControlError::Invalid { .. }), "{msg}");
    assert!(msg.contains("motors.n20.resistance_ohm"), "{msg}");
    assert!(msg.contains(&format!("line {line}")), "{msg}");
    assert!(msg.contains("positive"), "{msg}");
}

#[test]
fn override_for_an_unknown_actuator_is_rejected_naming_it() {
    let text = format!("{CONTROL_TOML}\n[actuators.pinky_mcp]\npid = {{ kp_v_per_rad = 30.0 }}\n");
    let msg = servo_error(&text);
    assert!(msg.contains("actuators.pinky_mcp"), "{msg}");
    assert!(msg.contains("no actuator 'pinky_mcp'"), "{msg}");
}

#[test]
fn unknown_field_in_an_override_is_reported_under_the_actuator() {
    let text = format!("{CONTROL_TOML}\n[actuators.thumb_mcp]\npid = {{ kp_v_per_deg = 30.0 }}\n");
    let err = parse(&text).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, ControlError::Syntax { .. }), "{msg}");
    assert!(msg.contains("actuators.thumb_mcp.pid"), "{msg}");
    assert!(msg.contains("kp_v_per_deg"), "{msg}");
}

#[test]
fn override_changes_only_its_actuator() {
    let model = common::hand();
    let text = format!("{CONTROL_TOML}\n[actuators.thumb_mcp]\npid = {{ kp_v_per_rad = 80.0 }}\n");
    let servo = HandServo::new(&model, &parse(&text).unwrap(), 0).unwrap();
    let k = servo.servo_stiffness();
    let thumb = model.actuator_id("thumb_mcp").unwrap().0;
    for a in 0..model.actuator_count() {
        // Kp k_t_out / R with k_t_out = 0.3 N m/A and R = 12 ohm.
        let kp = if a == thumb { 80.0 } else { 40.0 };
        assert!((k.actuator_stiffness()[a] - kp * 0.3 / 12.0).abs() < 1e-12);
    }
    // The other PID fields of the override are the defaults'.
    let p = parse(&text).unwrap();
    let o = &p.actuators["thumb_mcp"].pid;
    assert_eq!(o.ki_v_per_rad_s, p.defaults.pid.ki_v_per_rad_s);
    assert_eq!(o.kd_v_s_per_rad, p.defaults.pid.kd_v_s_per_rad);
}

#[test]
fn resistance_contradicting_the_model_stall_current_is_a_located_error() {
    // 6 V / 20 ohm = 0.3 A against the model's 0.5 A stall current.
    let text = CONTROL_TOML.replace("resistance_ohm = 12.0", "resistance_ohm = 20.0");
    let msg = servo_error(&text);
    assert!(msg.contains("motors.n20.resistance_ohm"), "{msg}");
    assert!(msg.contains("current_limit"), "{msg}");
    assert!(msg.contains("index_ring_swing"), "{msg}");
}

#[test]
fn no_load_speed_implying_an_efficiency_above_one_is_rejected() {
    // k_e_out = 5.52 V / (20 rpm) = 2.64 V s/rad > k_t_out = 0.3 N m/A would be fine (eta 0.11);
    // 300 rpm gives k_e_out = 0.176 < 0.3: eta = 1.7.
    let text = CONTROL_TOML.replace("no_load_speed_rpm = 70.0", "no_load_speed_rpm = 300.0");
    let msg = servo_error(&text);
    assert!(msg.contains("motors.n20.no_load_speed_rpm"), "{msg}");
    assert!(msg.contains("efficiency"), "{msg}");
}

#[test]
fn unknown_motor_type_is_rejected() {
    let text = CONTROL_TOML.replace("default_motor = \"n20\"", "default_motor = \"n30\"");
    let msg = parse(&text).unwrap_err().to_string();
    assert!(msg.contains("default_motor"), "{msg}");
    assert!(msg.contains("'n30'"), "{msg}");
}

#[test]
fn wrong_format_name_is_rejected() {
    let text = CONTROL_TOML.replace(
        "format = \"orchard-hand-control\"",
        "format = \"orchard-hand-model\"",
    );
    let msg = parse(&text).unwrap_err().to_string();
    assert!(msg.contains("format"), "{msg}");
}

#[test]
fn samples_per_reading_of_zero_is_rejected_naming_the_field_and_omitting_it_means_one() {
    let line = CONTROL_TOML
        .lines()
        .find(|l| l.starts_with("samples_per_reading"))
        .expect("the shipped file sets samples_per_reading");
    let zero = CONTROL_TOML.replace(line, "samples_per_reading = 0");
    let msg = parse(&zero).unwrap_err().to_string();
    assert!(msg.contains("sensor.samples_per_reading"), "{msg}");
    assert!(msg.contains("1..="), "{msg}");
    let omitted = parse(&CONTROL_TOML.replace(line, "")).unwrap();
    assert_eq!(omitted.defaults.sensor.samples_per_reading, 1);
    assert_eq!(
        ControlParams::builtin().defaults.sensor.samples_per_reading,
        16
    );
}
