//! `orchard-hand hertz`: one Hertz contact between a fingertip pad and a fruit
//! (`orchard_planning::hertz::hertz_contact` over `orchard_contact::hertz`, paper section 4.3
//! with eq. (15) corrected, docs/paper-notes.md erratum 5). This module parses the flags and
//! renders; the defaults and the computation are the library's.
//!
//! Text output is in the paper's units (mm, MPa); `--json` is SI with unit-suffixed names.

use orchard_contact::ElasticConstants;
use orchard_planning::hertz::{
    hertz_contact, BodyElastic, BodyReport, HertzBodySpec, HertzReport, HertzSpec,
};
use orchard_planning::PlanningError;

use crate::error::{bad_input, BadInputExt};
use crate::output::{print_json, print_text, OutputMode, Table};
use crate::units::{MM_PER_M, MPA_PER_PA};

#[derive(Debug, clap::Args)]
pub struct HertzArgs {
    /// Normal force, N.
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    pub force_n: f64,
    /// Radius of body 1 (fingertip pad), mm [default: the built-in hand's index pad, 10 mm].
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    pub r1_mm: Option<f64>,
    /// Radius of body 2 (fruit), mm; `inf` for a flat [default: half the 79 mm navel orange of
    /// paper Table 3].
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    pub r2_mm: Option<f64>,
    /// Material of body 1: a name (or unique prefix) from the material library [default: the
    /// library's default pad material].
    #[arg(long, value_name = "NAME", conflicts_with_all = ["e1_mpa", "nu1"])]
    pub material1: Option<String>,
    /// Material of body 2 [default: the library's default object material].
    #[arg(long, value_name = "NAME", conflicts_with_all = ["e2_mpa", "nu2"])]
    pub material2: Option<String>,
    /// Young's modulus of body 1, MPa (instead of --material1; needs --nu1).
    #[arg(long, value_name = "MPA", requires = "nu1")]
    pub e1_mpa: Option<f64>,
    /// Poisson's ratio of body 1.
    #[arg(long, value_name = "NU", requires = "e1_mpa")]
    pub nu1: Option<f64>,
    /// Young's modulus of body 2, MPa (instead of --material2; needs --nu2).
    #[arg(long, value_name = "MPA", requires = "nu2")]
    pub e2_mpa: Option<f64>,
    /// Poisson's ratio of body 2.
    #[arg(long, value_name = "NU", requires = "e2_mpa")]
    pub nu2: Option<f64>,
    /// Friction coefficient for the torsional limit [default: the material pair's, else the
    /// library's default pair's].
    #[arg(long, value_name = "MU")]
    pub mu: Option<f64>,
    /// Allowable peak pressure of body 2 for the bruise check, MPa [default: the material's].
    #[arg(long, value_name = "MPA")]
    pub allowable_mpa: Option<f64>,
}

/// One body of the spec from its flags: given constants (`--eN-mpa`/`--nuN`, MPa converted to
/// Pa), a material, or the library's default; the radius from mm.
fn body(
    material: &Option<String>,
    e_mpa: Option<f64>,
    nu: Option<f64>,
    r_mm: Option<f64>,
    n: u8,
) -> anyhow::Result<HertzBodySpec> {
    let elastic = match (e_mpa, nu) {
        (Some(e), Some(nu)) => BodyElastic::Constants(
            ElasticConstants::from_mpa(e, nu).bad_input_in(format!("--e{n}-mpa/--nu{n}"))?,
        ),
        _ => match material {
            Some(name) => BodyElastic::Material(name.clone()),
            None => BodyElastic::LibraryDefault,
        },
    };
    let radius_m = match r_mm {
        Some(mm) => Some(radius_m(mm, &format!("--r{n}-mm"))?),
        None => None,
    };
    Ok(HertzBodySpec { radius_m, elastic })
}

fn radius_m(mm: f64, flag: &str) -> anyhow::Result<f64> {
    if mm.is_nan() || mm <= 0.0 {
        return Err(bad_input(format!(
            "{flag}: must be > 0 (inf for a flat), got {mm}"
        )));
    }
    Ok(mm / MM_PER_M)
}

/// The flag of a field of [`HertzSpec`] named in a library error.
fn flag_of(field: &str) -> &str {
    match field {
        "force_n" => "--force-n",
        "body1.material" => "--material1",
        "body2.material" => "--material2",
        "body1.elastic" => "--e1-mpa/--nu1",
        "body2.elastic" => "--e2-mpa/--nu2",
        "body1.radius_m" => "--r1-mm",
        "body2.radius_m" => "--r2-mm",
        "allowable_pressure_pa" => "--allowable-mpa",
        "mu" => "--mu",
        other => other,
    }
}

/// The spec of the flags.
pub fn spec(args: &HertzArgs) -> anyhow::Result<HertzSpec> {
    Ok(HertzSpec {
        force_n: args.force_n,
        body1: body(&args.material1, args.e1_mpa, args.nu1, args.r1_mm, 1)?,
        body2: body(&args.material2, args.e2_mpa, args.nu2, args.r2_mm, 2)?,
        mu: args.mu,
        allowable_pressure_pa: args.allowable_mpa.map(|p| p / MPA_PER_PA),
    })
}

/// The report of the flags (`orchard_planning::hertz::hertz_contact`); every library error is
/// bad input, named by its flag.
pub fn hertz_report(args: &HertzArgs) -> anyhow::Result<HertzReport> {
    hertz_contact(&spec(args)?).map_err(|e| match e {
        PlanningError::Invalid { field, message } => {
            bad_input(format!("{}: {message}", flag_of(&field)))
        }
        other => bad_input(other),
    })
}

/// The text rendering (mm, MPa).
pub fn render(r: &HertzReport) -> String {
    let p = &r.patch;
    let name = |b: &BodyReport| b.material.clone().unwrap_or_else(|| "(given E, nu)".into());
    let mut s = format!(
        "Hertz contact: {} (R1 = {:.2} mm, E1 = {:.2} MPa, nu1 = {:.2}) on {} (R2 = {:.2} mm, E2 = {:.2} MPa, nu2 = {:.2}), F = {} N\n",
        name(&r.body1),
        r.body1.radius_m * MM_PER_M,
        r.body1.youngs_modulus_pa * MPA_PER_PA,
        r.body1.poisson_ratio,
        name(&r.body2),
        r.body2.radius_m * MM_PER_M,
        r.body2.youngs_modulus_pa * MPA_PER_PA,
        r.body2.poisson_ratio,
        r.patch.force_n,
    );
    let mut t = Table::new(["quantity", "value", "unit"]);
    let mut row = |q: &str, v: f64, digits: usize, u: &str| {
        t.row([q.to_string(), format!("{v:.digits$}"), u.to_string()])
    };
    row("E* (eq. 13)", p.e_star_pa * MPA_PER_PA, 3, "MPa");
    row("R (eq. 12)", p.effective_radius_m * MM_PER_M, 3, "mm");
    row(
        "indentation d (eq. 13)",
        p.indentation_m * MM_PER_M,
        4,
        "mm",
    );
    row(
        "contact radius a (eq. 14)",
        p.contact_radius_m * MM_PER_M,
        4,
        "mm",
    );
    row(
        "peak pressure p0 (eq. 15 corr.)",
        p.peak_pressure_pa * MPA_PER_PA,
        4,
        "MPa",
    );
    row("mean pressure", p.mean_pressure_pa * MPA_PER_PA, 4, "MPa");
    row(
        "normal stiffness 2E*a",
        p.normal_stiffness_n_per_m / MM_PER_M,
        3,
        "N/mm",
    );
    row(
        "tangential stiffness 8G*a",
        p.tangential_stiffness_n_per_m / MM_PER_M,
        3,
        "N/mm",
    );
    row(
        "torsional stiffness",
        r.patch.torsional_stiffness_nm_per_rad * MM_PER_M,
        4,
        "N mm/rad",
    );
    row(
        "rolling stiffness",
        r.patch.rolling_stiffness_x_nm_per_rad * MM_PER_M,
        4,
        "N mm/rad",
    );
    row(
        "torsional friction length e_n",
        r.patch.torsional_friction_length_m * MM_PER_M,
        4,
        "mm",
    );
    row("friction mu", r.mu, 3, "");
    row(
        "torsional friction limit",
        r.torsional_friction_limit_nm * MM_PER_M,
        4,
        "N mm",
    );
    s.push_str(&t.render());
    match &r.bruise_check {
        Some(b) => s.push_str(&format!(
            "bruise check: p0 = {:.4} MPa vs allowable {:.4} MPa: {} (margin {:.0} %, allowable force {:.3} N)\n",
            b.p0_pa * MPA_PER_PA,
            b.allowable_pa * MPA_PER_PA,
            if b.bruised { "BRUISED" } else { "ok" },
            b.margin * 100.0,
            b.allowable_force_n
        )),
        None => s.push_str("bruise check: no allowable pressure known for body 2 (use --allowable-mpa)\n"),
    }
    s
}

pub fn run(args: &HertzArgs, out: OutputMode) -> anyhow::Result<()> {
    let report = hertz_report(args)?;
    if out.json {
        print_json(&report)
    } else {
        print_text(&render(&report))
    }
}
