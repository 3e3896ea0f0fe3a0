//! Closing a hand along a synergy until its links touch the object (issue: grasp synthesis,
//! step 2).
//!
//! # The rule
//! Start at the preshape `u0` (actuator positions) and move every actuator `a` at its synergy
//! speed `s_a >= 0` (rad or m per unit of the closing parameter `t`): `u_a(t) = u0_a + s_a t`.
//! Actuator `a` stops when
//! - any link it moves (the links distal to a joint it drives, through the coupling, so the
//!   coupled index/ring swing stops when either finger touches) touches the object: its signed
//!   distance is at most `touch_tolerance` (and at least `-penetration_tolerance`), or
//! - it reaches the end of its feasible range (the actuator bounds with the joint limits mapped
//!   through the coupling, [`orchard_kinematics::ActuatorBounds`]), or
//! - a link it moves touches another part of the hand (the palm, another finger:
//!   [`ProximityOracle::self_distance`], with [`ClosingOptions::self_contact`]): a finger that
//!   misses the object closes onto the palm and rests there, it does not pass through it.
//!   Self-distances are costly (every allowed pair of the hand), so the hand is first closed
//!   without them; only when that closing ends with a part of the hand inside another (deeper
//!   than `penetration_tolerance`) is it closed again from the preshape, watching the objects
//!   that penetrated (and again, up to three times, while new ones do). Objects already within
//!   the touch band of another part in the preshape are not watched.
//!
//! The other actuators keep closing. The closing ends when no actuator moves.
//!
//! # Stepping (conservative advancement)
//! Each step advances `t` by `h`. A point `p` of link `L` moves, per unit `t`, at most
//! `v_L = sum_k |dq_k/dt| * lever_k(L)` over the revolute DOFs `k` on the path to `L`, with
//! `lever_k(L) = |o_L - o_k| + reach(L)` (`o_k` the origin of the child link of DOF `k`, which
//! lies on its axis, `o_L` the origin of `L`, `reach(L)` the largest distance of `L`'s geometry
//! from `o_L`); prismatic DOFs add `|dq_k/dt|`. So `h_L = (d_L - touch_tolerance / 2) / v_L`
//! cannot make `L` pass through the object, however long it is (far from the object a few
//! steps cover the whole approach). To avoid crawling when a link slides along the object, the
//! step may also grow geometrically from the last accepted one; such a grown step is capped so
//! that no point moves more than `max_displacement` (no tunnelling through thin objects), and a
//! step that ends with a penetration deeper than `penetration_tolerance` is halved until it
//! does not.
//!
//! The object is seen only through a [`ProximityOracle`]: signed distances of the hand's
//! geometry objects, each fixed to one link, to the grasped object.

use nalgebra::Isometry3;
use orchard_kinematics::{forward_kinematics, ActuatorBounds, KinematicsData};
use orchard_model::{ActuatorVector, HandModel, JointKind, JointVector, LinkId};
use serde::Serialize;

use crate::PlanningError;

/// Signed distances between the hand's geometry objects and the grasped object.
pub trait ProximityOracle {
    /// Number of hand geometry objects.
    fn len(&self) -> usize;
    /// True when there is no geometry.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The link geometry object `i` is fixed to.
    fn link(&self, i: usize) -> LinkId;
    /// The largest distance of any point of object `i` from its link's origin, m.
    fn reach(&self, i: usize) -> f64;
    /// Places the hand's geometry for the link placements `hand_from_link` (H).
    fn update(&mut self, hand_from_link: &[Isometry3<f64>]);
    /// Signed distance (m; negative: penetration depth) of object `i` to the grasped object for
    /// the placements of the last [`ProximityOracle::update`].
    fn distance(&mut self, i: usize) -> f64;
    /// Signed distance (m) of hand object `i` to the nearest other hand object it may collide
    /// with (a finger against the palm or another finger), for the placements of the last
    /// update; `f64::INFINITY` (the default) when the oracle has no self-collision geometry.
    /// The closing needs it only near contact: an oracle may return a lower bound when the
    /// true distance is well above [`ClosingOptions::touch_tolerance`] (at least 1 mm).
    fn self_distance(&mut self, _i: usize) -> f64 {
        f64::INFINITY
    }
}

/// Settings of [`close_hand`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ClosingOptions {
    /// A link touches when its signed distance is at most this, m.
    pub touch_tolerance: f64,
    /// Largest admissible penetration, m (issue 8: 0.1 mm).
    pub penetration_tolerance: f64,
    /// Largest motion of any point of the hand in one step grown beyond the conservative one,
    /// m (a conservative step, which cannot reach the object, is not capped).
    pub max_displacement: f64,
    /// Most steps before the closing gives up (status [`ClosingStatus::StepLimit`]).
    pub max_steps: usize,
    /// Stop an actuator when a link it moves touches another part of the hand (module docs).
    pub self_contact: bool,
}

impl Default for ClosingOptions {
    fn default() -> Self {
        Self {
            touch_tolerance: 1e-4,
            penetration_tolerance: 1e-4,
            max_displacement: 2e-3,
            max_steps: 400,
            self_contact: true,
        }
    }
}

/// Why an actuator stopped.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "stop", rename_all = "snake_case")]
pub enum ActuatorStop {
    /// Its synergy speed is zero: it holds the preshape.
    Held,
    /// A link it moves touched the object (`link` is the first one found).
    Touch { link: String },
    /// It reached the end of its feasible range.
    Limit,
    /// A link it moves touched another part of the hand (`link` is the first one found).
    SelfContact { link: String },
    /// Still moving when the step limit was reached.
    Moving,
}

/// How the closing ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum ClosingStatus {
    /// Every actuator stopped by touch, limit or hold.
    Closed,
    /// The preshape already penetrates the object deeper than the tolerance.
    PreshapePenetrates { link: String, depth: f64 },
    /// `max_steps` steps were not enough.
    StepLimit,
    /// The closing was never started (a candidate rejected before it, e.g. bad input to
    /// [`close_hand`]); `reason` says why.
    NotStarted { reason: String },
}

impl std::fmt::Display for ClosingStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ClosingStatus::Closed => write!(f, "closed"),
            ClosingStatus::PreshapePenetrates { link, depth } => write!(
                f,
                "the preshape already penetrates the object ({link}, {:.2} mm)",
                depth * 1e3
            ),
            ClosingStatus::StepLimit => write!(f, "the closing did not end within its step limit"),
            ClosingStatus::NotStarted { reason } => {
                write!(f, "the closing did not start: {reason}")
            }
        }
    }
}

/// The result of [`close_hand`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Closing {
    pub status: ClosingStatus,
    /// Final actuator positions.
    pub actuator_positions: ActuatorVector,
    /// Final joint positions.
    pub joint_positions: JointVector,
    /// Why each actuator stopped, in actuator order.
    pub stops: Vec<ActuatorStop>,
    /// Final signed distance of every geometry object, m.
    pub distances: Vec<f64>,
    /// Geometry objects whose final distance is within the touch band.
    pub touching: Vec<usize>,
    /// Accepted steps.
    pub steps: usize,
    /// Forward-kinematics evaluations (each followed by distance queries).
    pub evaluations: usize,
}

impl Closing {
    /// A closing that never started (for reports of candidates rejected before it): status
    /// [`ClosingStatus::NotStarted`] with `reason`, no stops, every position 0.
    pub fn empty(model: &HandModel, reason: impl Into<String>) -> Self {
        Closing {
            status: ClosingStatus::NotStarted {
                reason: reason.into(),
            },
            actuator_positions: model.zero_actuators(),
            joint_positions: model.zero_joints(),
            stops: Vec::new(),
            distances: Vec::new(),
            touching: Vec::new(),
            steps: 0,
            evaluations: 0,
        }
    }
}

/// Which links each actuator moves, and per link which DOFs lie on its path: computed once per
/// model.
#[derive(Clone, Debug)]
pub struct ClosingModel {
    /// `moves[a][l]`: actuator `a` moves link `l`.
    moves: Vec<Vec<bool>>,
    /// Per link: (dof, child link of the dof's joint, revolute?) on its path, root first.
    paths: Vec<Vec<(usize, usize, bool)>>,
    bounds: ActuatorBounds,
}

impl ClosingModel {
    /// Precomputes the actuator-to-link map and the feasible actuator ranges.
    pub fn new(model: &HandModel) -> Result<Self, PlanningError> {
        let n_links = model.links().len();
        let mut paths = Vec::with_capacity(n_links);
        for l in 0..n_links {
            let path: Vec<(usize, usize, bool)> = model
                .joint_path(LinkId(l))
                .into_iter()
                .filter_map(|j| {
                    let joint = &model.joints()[j.0];
                    joint.dof.map(|d| {
                        let revolute = matches!(
                            joint.kind,
                            JointKind::Revolute { .. } | JointKind::Continuous { .. }
                        );
                        (d.0, joint.child.0, revolute)
                    })
                })
                .collect();
            paths.push(path);
        }
        let mut moves = vec![vec![false; n_links]; model.actuator_count()];
        for (l, path) in paths.iter().enumerate() {
            for &(dof, _, _) in path {
                let drive = &model.coupling().drives[dof];
                if drive.ratio != 0.0 {
                    moves[drive.actuator.0][l] = true;
                }
            }
        }
        let bounds = ActuatorBounds::from_model(model)?;
        Ok(Self {
            moves,
            paths,
            bounds,
        })
    }

    /// The feasible actuator ranges used.
    pub fn bounds(&self) -> &ActuatorBounds {
        &self.bounds
    }

    /// True when actuator `a` moves link `l`.
    pub fn moves(&self, a: usize, l: LinkId) -> bool {
        self.moves[a][l.0]
    }
}

/// Closes the hand from `preshape` along `synergy` (see the module docs).
///
/// Errors: vectors of the wrong length, a negative or non-finite speed, a preshape outside the
/// feasible actuator range.
pub fn close_hand(
    model: &HandModel,
    closing_model: &ClosingModel,
    data: &mut KinematicsData,
    oracle: &mut dyn ProximityOracle,
    preshape: &ActuatorVector,
    synergy: &ActuatorVector,
    options: &ClosingOptions,
) -> Result<Closing, PlanningError> {
    let n_act = model.actuator_count();
    if preshape.len() != n_act || synergy.len() != n_act {
        return Err(PlanningError::invalid(
            "preshape/synergy",
            format!(
                "{} and {} entries for {n_act} actuators",
                preshape.len(),
                synergy.len()
            ),
        ));
    }
    for (a, (&u, &s)) in preshape
        .as_slice()
        .iter()
        .zip(synergy.as_slice())
        .enumerate()
    {
        let name = &model.actuators()[a].name;
        if !(s.is_finite() && s >= 0.0) {
            return Err(PlanningError::invalid(
                format!("synergy.{name}"),
                format!("speed must be finite and >= 0, got {s}"),
            ));
        }
        let lim = closing_model.bounds.limits[a];
        if !(u.is_finite() && lim.contains(u, 1e-9)) {
            return Err(PlanningError::invalid(
                format!("preshape.{name}"),
                format!(
                    "{u} rad is outside the feasible range [{}, {}]",
                    lim.lower, lim.upper
                ),
            ));
        }
    }
    let n_geo = oracle.len();
    // First without watching for self-contact (cheap); while a closing ends with a part of the
    // hand in another, again from the preshape watching the objects that penetrate.
    let mut watched = vec![false; n_geo];
    let mut evaluations = 0;
    let mut pass = 0;
    loop {
        let mut closing = close_watching(
            model,
            closing_model,
            data,
            oracle,
            preshape,
            synergy,
            options,
            &watched,
        );
        evaluations += closing.evaluations;
        let mut more = false;
        if options.self_contact
            && pass < SELF_CONTACT_PASSES
            && closing.status == ClosingStatus::Closed
        {
            for (i, w) in watched.iter_mut().enumerate() {
                if !*w && oracle.self_distance(i) < -options.penetration_tolerance {
                    *w = true;
                    more = true;
                }
            }
        }
        if !more {
            closing.evaluations = evaluations;
            return Ok(closing);
        }
        pass += 1;
    }
}

/// Most closings again with more objects watched for self-contact (module docs).
const SELF_CONTACT_PASSES: usize = 3;

/// The closing loop of [`close_hand`] (checked input), watching the objects `watched` for
/// self-contact.
#[allow(clippy::too_many_arguments)]
fn close_watching(
    model: &HandModel,
    closing_model: &ClosingModel,
    data: &mut KinematicsData,
    oracle: &mut dyn ProximityOracle,
    preshape: &ActuatorVector,
    synergy: &ActuatorVector,
    options: &ClosingOptions,
    watched: &[bool],
) -> Closing {
    let n_act = model.actuator_count();
    let n_geo = oracle.len();
    let links: Vec<usize> = (0..n_geo).map(|i| oracle.link(i).0).collect();
    let reach: Vec<f64> = (0..n_geo).map(|i| oracle.reach(i)).collect();
    let n_links = model.links().len();

    let mut u = preshape.clone();
    let mut stops: Vec<Option<ActuatorStop>> = (0..n_act)
        .map(|a| (synergy[a] == 0.0).then_some(ActuatorStop::Held))
        .collect();
    let mut dist = vec![f64::INFINITY; n_geo];
    // Self-contact: per object its distance to the rest of the hand, and whether it is watched.
    let mut self_dist = vec![f64::INFINITY; n_geo];
    let mut watched = watched.to_vec();
    let mut evaluations = 0usize;

    let evaluate = |u: &ActuatorVector,
                    data: &mut KinematicsData,
                    oracle: &mut dyn ProximityOracle,
                    dist: &mut [f64],
                    self_dist: &mut [f64],
                    watched: &[bool],
                    which: &dyn Fn(usize) -> bool|
     -> JointVector {
        let q = model.joints_from_actuators(u);
        forward_kinematics(model, data, &q);
        oracle.update(&data.hand_from_link);
        for (i, d) in dist.iter_mut().enumerate() {
            if which(i) {
                *d = oracle.distance(i);
                if watched[i] {
                    self_dist[i] = oracle.self_distance(i);
                }
            }
        }
        q
    };

    let mut q = evaluate(
        &u,
        data,
        oracle,
        &mut dist,
        &mut self_dist,
        &watched,
        &|_| true,
    );
    evaluations += 1;
    for i in 0..n_geo {
        if self_dist[i] <= options.touch_tolerance {
            watched[i] = false;
            self_dist[i] = f64::INFINITY;
        }
    }
    if let Some((i, &d)) = dist
        .iter()
        .enumerate()
        .filter(|(_, d)| **d < -options.penetration_tolerance)
        .min_by(|a, b| a.1.total_cmp(b.1))
    {
        return Closing {
            status: ClosingStatus::PreshapePenetrates {
                link: model.links()[links[i]].name.clone(),
                depth: -d,
            },
            actuator_positions: u,
            joint_positions: q,
            stops: stops
                .into_iter()
                .map(|s| s.unwrap_or(ActuatorStop::Moving))
                .collect(),
            touching: touching_of(&dist, options),
            distances: dist,
            steps: 0,
            evaluations,
        };
    }

    let mut steps = 0usize;
    let mut last_h = 0.0f64;
    let mut link_speed = vec![0.0f64; n_links];
    let mut status = ClosingStatus::StepLimit;
    loop {
        // Stops: touch, then limits.
        for a in 0..n_act {
            if stops[a].is_some() {
                continue;
            }
            if let Some(i) = (0..n_geo)
                .find(|&i| dist[i] <= options.touch_tolerance && closing_model.moves[a][links[i]])
            {
                stops[a] = Some(ActuatorStop::Touch {
                    link: model.links()[links[i]].name.clone(),
                });
                continue;
            }
            if let Some(i) = (0..n_geo).find(|&i| {
                self_dist[i] <= options.touch_tolerance && closing_model.moves[a][links[i]]
            }) {
                stops[a] = Some(ActuatorStop::SelfContact {
                    link: model.links()[links[i]].name.clone(),
                });
                continue;
            }
            if u[a] >= closing_model.bounds.limits[a].upper - 1e-12 {
                stops[a] = Some(ActuatorStop::Limit);
            }
        }
        let active: Vec<usize> = (0..n_act).filter(|&a| stops[a].is_none()).collect();
        if active.is_empty() {
            status = ClosingStatus::Closed;
            break;
        }
        if steps >= options.max_steps {
            break;
        }
        // Speed bound of every link for the active actuators.
        let origin = |l: usize| data.hand_from_link[l].translation.vector;
        for (l, speed) in link_speed.iter_mut().enumerate() {
            let o_l = origin(l);
            *speed = 0.0;
            for &(dof, child, revolute) in &closing_model.paths[l] {
                let drive = &model.coupling().drives[dof];
                let a = drive.actuator.0;
                if stops[a].is_some() {
                    continue;
                }
                let qdot = (drive.ratio * synergy[a]).abs();
                let lever = if revolute {
                    (o_l - origin(child)).norm()
                } else {
                    1.0
                };
                // reach of the link's geometry is added per object below
                *speed += qdot * lever;
            }
        }
        let mut h_cons = f64::INFINITY;
        let mut h_disp = f64::INFINITY;
        for i in 0..n_geo {
            let l = links[i];
            let v =
                link_speed[l] + angular_rate(model, closing_model, &stops, synergy, l) * reach[i];
            if v <= 0.0 {
                continue;
            }
            h_cons = h_cons.min((dist[i] - 0.5 * options.touch_tolerance).max(0.0) / v);
            h_disp = h_disp.min(options.max_displacement / v);
        }
        let mut h_lim = f64::INFINITY;
        for &a in &active {
            h_lim = h_lim.min((closing_model.bounds.limits[a].upper - u[a]) / synergy[a]);
        }
        // The conservative step cannot pass through the object whatever its length; only the
        // growth beyond it is capped by the displacement bound.
        let mut h = h_cons.max((2.0 * last_h).min(h_disp)).min(h_lim);
        if !h.is_finite() || h <= 0.0 {
            h = h_lim.min(h_disp);
        }
        // Try the step; halve while it penetrates too deep.
        let moving = |i: usize| active.iter().any(|&a| closing_model.moves[a][links[i]]);
        let mut trial_dist = dist.clone();
        let mut trial_self = self_dist.clone();
        let mut accepted = false;
        for _ in 0..40 {
            let mut trial = u.clone();
            for &a in &active {
                trial[a] = (u[a] + h * synergy[a]).min(closing_model.bounds.limits[a].upper);
            }
            let q_trial = evaluate(
                &trial,
                data,
                oracle,
                &mut trial_dist,
                &mut trial_self,
                &watched,
                &moving,
            );
            evaluations += 1;
            let too_deep = (0..n_geo).any(|i| {
                moving(i)
                    && (trial_dist[i] < -options.penetration_tolerance
                        || trial_self[i] < -options.penetration_tolerance)
            });
            if !too_deep {
                u = trial;
                q = q_trial;
                dist.copy_from_slice(&trial_dist);
                self_dist.copy_from_slice(&trial_self);
                accepted = true;
                break;
            }
            h *= 0.5;
        }
        if !accepted {
            // Cannot advance without penetrating: stop the actuators that move a penetrating
            // link here (their links are in contact to within the bisection's resolution).
            for &a in &active {
                if let Some(i) = (0..n_geo).find(|&i| {
                    closing_model.moves[a][links[i]]
                        && trial_dist[i] < -options.penetration_tolerance
                }) {
                    stops[a] = Some(ActuatorStop::Touch {
                        link: model.links()[links[i]].name.clone(),
                    });
                } else if let Some(i) = (0..n_geo).find(|&i| {
                    closing_model.moves[a][links[i]]
                        && trial_self[i] < -options.penetration_tolerance
                }) {
                    stops[a] = Some(ActuatorStop::SelfContact {
                        link: model.links()[links[i]].name.clone(),
                    });
                }
            }
            // Restore the data to the accepted configuration.
            q = evaluate(
                &u,
                data,
                oracle,
                &mut dist,
                &mut self_dist,
                &watched,
                &|_| true,
            );
            evaluations += 1;
        }
        last_h = h;
        steps += 1;
    }
    let stops = stops
        .into_iter()
        .map(|s| s.unwrap_or(ActuatorStop::Moving))
        .collect();
    Closing {
        status,
        actuator_positions: u,
        joint_positions: q,
        stops,
        touching: touching_of(&dist, options),
        distances: dist,
        steps,
        evaluations,
    }
}

/// Sum of the joint rates of the active revolute DOFs on the path to link `l`: the link's
/// angular speed bound, which times a radius bounds the extra speed of points away from the
/// link origin.
fn angular_rate(
    model: &HandModel,
    cm: &ClosingModel,
    stops: &[Option<ActuatorStop>],
    synergy: &ActuatorVector,
    l: usize,
) -> f64 {
    cm.paths[l]
        .iter()
        .filter(|(_, _, revolute)| *revolute)
        .map(|&(dof, _, _)| {
            let drive = &model.coupling().drives[dof];
            if stops[drive.actuator.0].is_some() {
                0.0
            } else {
                (drive.ratio * synergy[drive.actuator.0]).abs()
            }
        })
        .sum()
}

fn touching_of(dist: &[f64], options: &ClosingOptions) -> Vec<usize> {
    dist.iter()
        .enumerate()
        .filter(|(_, d)| **d <= options.touch_tolerance)
        .map(|(i, _)| i)
        .collect()
}
