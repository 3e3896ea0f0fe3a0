//! `orchard-hand hertz`: one Hertz contact between a fingertip pad and a fruit
//! (`orchard_contact::hertz`, paper section 4.3 with eq. (15) corrected, docs/paper-notes.md erratum 5).
//!
//! Text output is in the paper's units (mm, MPa); `--json` is SI with unit-suffixed names.

use orchard_contact::{BruiseCheck, ElasticConstants, HertzPair, HertzPatch, MaterialLibrary};
use serde::Serialize;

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

/// One body as used: where its constants came from.
#[derive(Debug, Serialize)]
pub struct BodyReport {
    /// Material name, or `null` when given by `--eN-mpa`/`--nuN`.
    pub material: Option<String>,
    pub radius_m: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
}

/// The `--json` report (SI).
#[derive(Debug, Serialize)]
pub struct HertzReport {
    pub body1: BodyReport,
    pub body2: BodyReport,
    pub patch: HertzPatch,
    pub mu: f64,
    /// Where mu came from: `option`, `material_pair` or `default`.
    pub mu_source: &'static str,
    /// Full-slip torsional friction limit `mu e_n F` (`(3 pi / 16) mu a F` for a circle), N m.
    pub torsional_friction_limit_nm: f64,
    /// Peak pressure against body 2's allowable pressure; `null` when none is known.
    pub bruise_check: Option<BruiseCheck>,
}

/// A material by exact name, or by a prefix that matches exactly one name (`resin`).
fn find_material<'a>(
    lib: &'a MaterialLibrary,
    name: &str,
    flag: &str,
) -> anyhow::Result<&'a orchard_contact::Material> {
    lib.resolve(name).bad_input_in(flag)
}

fn body(
    lib: &MaterialLibrary,
    material: &Option<String>,
    default: &str,
    e_mpa: Option<f64>,
    nu: Option<f64>,
    n: u8,
) -> anyhow::Result<(Option<orchard_contact::Material>, ElasticConstants)> {
    match (e_mpa, nu) {
        (Some(e), Some(nu)) => {
            let c =
                ElasticConstants::from_mpa(e, nu).bad_input_in(format!("--e{n}-mpa/--nu{n}"))?;
            Ok((None, c))
        }
        _ => {
            let name = material.as_deref().unwrap_or(default);
            let m = find_material(lib, name, &format!("--material{n}"))?;
            Ok((Some(m.clone()), m.elastic))
        }
    }
}

fn radius_m(mm: f64, flag: &str) -> anyhow::Result<f64> {
    if mm.is_nan() || mm <= 0.0 {
        return Err(bad_input(format!(
            "{flag}: must be > 0 (inf for a flat), got {mm}"
        )));
    }
    Ok(mm / MM_PER_M)
}

/// Computes the report (all library calls; bad values are bad input).
pub fn hertz_report(args: &HertzArgs) -> anyhow::Result<HertzReport> {
    let lib = MaterialLibrary::builtin();
    let defaults = lib.defaults()?;
    let (m1, e1) = body(
        &lib,
        &args.material1,
        &defaults.pad_material,
        args.e1_mpa,
        args.nu1,
        1,
    )?;
    let (m2, e2) = body(
        &lib,
        &args.material2,
        &defaults.object_material,
        args.e2_mpa,
        args.nu2,
        2,
    )?;
    let r1 = match args.r1_mm {
        Some(mm) => radius_m(mm, "--r1-mm")?,
        None => orchard_model::builtin::orchard_hand()
            .finger_by_name("index")
            .and_then(|f| f.pad_radius)
            .ok_or_else(|| anyhow::anyhow!("the built-in hand has no index pad radius"))?,
    };
    let r2 = match args.r2_mm {
        Some(mm) => radius_m(mm, "--r2-mm")?,
        None => orchard_planning::hertz_default_fruit()?.diameter / 2.0,
    };
    let pair = HertzPair::spheres(r1, e1, r2, e2).bad_input()?;
    let patch = pair.at_force(args.force_n).bad_input_in("--force-n")?;
    let (mu, mu_source) = match (args.mu, &m1, &m2) {
        (Some(mu), _, _) => {
            if !(mu.is_finite() && mu >= 0.0) {
                return Err(bad_input(format!(
                    "--mu: must be finite and >= 0, got {mu}"
                )));
            }
            (mu, "option")
        }
        (None, Some(a), Some(b)) => match lib.friction(&a.name, &b.name) {
            Ok(mu) => (mu, "material_pair"),
            Err(_) => (lib.default_friction()?, "default"),
        },
        _ => (lib.default_friction()?, "default"),
    };
    let allowable_pa = match args.allowable_mpa {
        Some(p) => Some(p / MPA_PER_PA),
        None => m2.as_ref().and_then(|m| m.allowable_pressure),
    };
    let bruise_check = match allowable_pa {
        Some(p) => Some(patch.bruise_check(p).bad_input_in("--allowable-mpa")?),
        None => None,
    };
    let report_body =
        |m: &Option<orchard_contact::Material>, r: f64, e: &ElasticConstants| BodyReport {
            material: m.as_ref().map(|m| m.name.clone()),
            radius_m: r,
            youngs_modulus_pa: e.youngs_modulus,
            poisson_ratio: e.poisson_ratio,
        };
    Ok(HertzReport {
        body1: report_body(&m1, r1, &e1),
        body2: report_body(&m2, r2, &e2),
        torsional_friction_limit_nm: patch.torsional_friction_limit(mu),
        patch,
        mu,
        mu_source,
        bruise_check,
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
