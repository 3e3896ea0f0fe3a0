//! The immutable hand description.
//!
//! Topology: `links[0]` is the root (the hand frame H). Every other link has exactly one parent
//! joint; `links` and `joints` are stored in topological order (a parent link always comes before
//! its children, and joint `j`'s child link comes after its parent link), so forward kinematics is
//! one pass over `joints` in order. Use [`HandModel::new`] to build a model: it checks and sorts.

use nalgebra::{Isometry3, Point3, Unit, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{ModelError, ModelWarning};
use crate::vectors::{ActuatorVector, JointVector};

/// Index of a link in [`HandModel::links`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct LinkId(pub usize);

/// Index of a joint in [`HandModel::joints`] (fixed joints included).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct JointId(pub usize);

/// Index of a degree of freedom: an entry of a [`JointVector`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct DofId(pub usize);

/// Index of an actuator: an entry of an [`ActuatorVector`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct ActuatorId(pub usize);

/// What a joint lets its child link do relative to its parent.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum JointKind {
    /// Rotation about `axis` (unit, in the joint frame), with limits.
    Revolute { axis: Unit<Vector3<f64>> },
    /// Rotation about `axis` without position limits.
    Continuous { axis: Unit<Vector3<f64>> },
    /// Translation along `axis` (unit, in the joint frame).
    Prismatic { axis: Unit<Vector3<f64>> },
    /// No motion.
    Fixed,
}

impl JointKind {
    /// True for joints that have a degree of freedom.
    pub fn is_movable(&self) -> bool {
        !matches!(self, JointKind::Fixed)
    }
    /// The motion axis in the joint frame, if any.
    pub fn axis(&self) -> Option<Unit<Vector3<f64>>> {
        match self {
            JointKind::Revolute { axis }
            | JointKind::Continuous { axis }
            | JointKind::Prismatic { axis } => Some(*axis),
            JointKind::Fixed => None,
        }
    }
}

/// The unit vector along `v`, computed without overflow or underflow: `v` is divided by its
/// largest `|component|` before the norm is taken, so `[1e308, 1e308, 0]` gives
/// `[1/sqrt 2, 1/sqrt 2, 0]` (not `[0, 0, 0]` from an infinite norm) and `[1e-300, 0, 0]` gives
/// `[1, 0, 0]`. `None` when `v` is zero or has a non-finite component. Use it for joint axes.
pub fn unit_axis(v: &Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
    if !v.iter().all(|x| x.is_finite()) {
        return None;
    }
    let m = v.amax();
    if m == 0.0 {
        return None;
    }
    let scaled = v / m;
    let n = scaled.norm();
    // 1 <= n <= sqrt 3 after scaling: the division is exact to rounding.
    Some(Unit::new_unchecked(scaled / n))
}

/// Position limits of a movable joint, in rad (revolute) or m (prismatic); `lower <= upper`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    pub lower: f64,
    pub upper: f64,
}

impl JointLimits {
    /// Unbounded (continuous joints).
    pub const UNBOUNDED: JointLimits = JointLimits {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
    };
    /// True when `lower <= x <= upper`, with a tolerance.
    pub fn contains(&self, x: f64, tol: f64) -> bool {
        x >= self.lower - tol && x <= self.upper + tol
    }
    /// `x` clamped into the limits.
    pub fn clamp(&self, x: f64) -> f64 {
        x.clamp(self.lower, self.upper)
    }
}

/// A joint connecting `parent` to `child`.
///
/// The child link frame is `parent_from_child = origin * motion(q)`, where `origin` is the fixed
/// placement of the joint frame in the parent link frame and `motion(q)` rotates about or slides
/// along `kind.axis()`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub parent: LinkId,
    pub child: LinkId,
    /// Placement of the joint frame in the parent link's frame (`parent_from_joint`).
    pub origin: Isometry3<f64>,
    /// Position limits; [`JointLimits::UNBOUNDED`] for continuous joints, ignored for fixed ones.
    pub limits: JointLimits,
    /// Maximum joint effort, N m or N, if known.
    pub effort_limit: Option<f64>,
    /// Maximum joint speed, rad/s or m/s, if known.
    pub velocity_limit: Option<f64>,
    /// The degree of freedom this joint owns (`None` for fixed joints). Set by [`HandModel::new`].
    pub dof: Option<DofId>,
}

/// A capsule (segment swept by a sphere) in a link's frame, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Capsule {
    pub a: Point3<f64>,
    pub b: Point3<f64>,
    pub radius: f64,
}

/// Collision geometry of a link, in the link frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Geometry {
    Capsule(Capsule),
    Sphere {
        center: Point3<f64>,
        radius: f64,
    },
    /// Axis-aligned box in the frame `pose` (half extents, m).
    Box {
        pose: Isometry3<f64>,
        half_extents: Vector3<f64>,
    },
    /// A cylinder along the z axis of `pose`.
    Cylinder {
        pose: Isometry3<f64>,
        radius: f64,
        length: f64,
    },
    /// A mesh file that was referenced; `resolved` is false when the file was not found.
    Mesh {
        pose: Isometry3<f64>,
        filename: String,
        scale: Vector3<f64>,
        resolved: bool,
    },
}

/// A rigid body of the hand.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Link {
    pub name: String,
    /// The joint whose child this link is; `None` only for the root.
    pub parent_joint: Option<JointId>,
    /// Mass, kg (0 when unknown).
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub center_of_mass: Point3<f64>,
    /// Collision geometry in the link frame.
    pub collision: Vec<Geometry>,
}

/// The role of a finger, for algorithms that need one (the Kapandji test, gestures).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FingerRole {
    Thumb,
    Index,
    Middle,
    Ring,
    Little,
    Other,
}

impl FingerRole {
    /// The snake_case name, as serde writes it: `thumb`, `index`, `middle`, `ring`, `little`,
    /// `other`.
    pub fn name(self) -> &'static str {
        match self {
            FingerRole::Thumb => "thumb",
            FingerRole::Index => "index",
            FingerRole::Middle => "middle",
            FingerRole::Ring => "ring",
            FingerRole::Little => "little",
            FingerRole::Other => "other",
        }
    }
}

/// A finger: a serial chain from its base link to its tip link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Finger {
    pub name: String,
    pub role: FingerRole,
    /// The link the finger is mounted on (the palm for all fingers of the orchard hand).
    pub base_link: LinkId,
    /// The fingertip link (for the orchard hand, the fixed D-H row-5 frame at the tip point).
    pub tip_link: LinkId,
    /// Movable joints from base to tip, in chain order.
    pub joints: Vec<JointId>,
    /// Fingertip pad radius, m (contact curvature for Hertz), if known.
    pub pad_radius: Option<f64>,
    /// Named landmarks on the finger: (name, link, point in link frame), e.g. the proximal (MCP)
    /// joint centre used by the Kapandji test.
    pub landmarks: Vec<Landmark>,
}

/// A named point fixed to a link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Landmark {
    pub name: String,
    pub link: LinkId,
    /// Point in the link frame, m.
    pub point: Point3<f64>,
}

/// A motor with its gearbox, driving one or more joints through the [`Coupling`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Actuator {
    pub name: String,
    /// Gear ratio (motor turns per output turn), if known.
    pub gear_ratio: Option<f64>,
    /// Output torque per motor current, N m / A (gearbox included), if known.
    pub torque_constant: Option<f64>,
    /// Stall torque at the output shaft, N m: the actuator's torque limit.
    pub stall_torque: Option<f64>,
    /// Stall (maximum) current, A.
    pub current_limit: Option<f64>,
    /// Actuator position limits (in actuator units, rad at the output).
    pub limits: JointLimits,
}

/// How one degree of freedom is driven: `q[dof] = ratio * u[actuator] + offset`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointDrive {
    pub actuator: ActuatorId,
    pub ratio: f64,
    pub offset: f64,
}

/// The linear map from actuator positions to joint positions, one [`JointDrive`] per DOF.
///
/// Joint velocities map the same way without the offset; efforts map back by the transpose:
/// `tau_u = A^T tau_q` (virtual work).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Coupling {
    /// One drive per DOF, in DOF order.
    pub drives: Vec<JointDrive>,
    /// Number of actuators.
    pub actuator_count: usize,
}

impl Coupling {
    /// Joint positions for actuator positions.
    pub fn joint_positions(&self, u: &ActuatorVector) -> JointVector {
        debug_assert_eq!(u.len(), self.actuator_count);
        JointVector::from_vec(
            self.drives
                .iter()
                .map(|d| d.ratio * u[d.actuator.0] + d.offset)
                .collect(),
        )
    }
    /// Joint velocities for actuator velocities (no offset).
    pub fn joint_velocities(&self, du: &ActuatorVector) -> JointVector {
        JointVector::from_vec(
            self.drives
                .iter()
                .map(|d| d.ratio * du[d.actuator.0])
                .collect(),
        )
    }
    /// Actuator efforts equivalent to joint efforts, `A^T tau_q`.
    pub fn actuator_efforts(&self, tau_q: &JointVector) -> ActuatorVector {
        let mut tau_u = ActuatorVector::zeros(self.actuator_count);
        for (i, d) in self.drives.iter().enumerate() {
            tau_u[d.actuator.0] += d.ratio * tau_q[i];
        }
        tau_u
    }
    /// The dense matrix `A = dq/du` (n_dof x n_actuators).
    pub fn matrix(&self) -> nalgebra::DMatrix<f64> {
        let mut a = nalgebra::DMatrix::zeros(self.drives.len(), self.actuator_count);
        for (i, d) in self.drives.iter().enumerate() {
            a[(i, d.actuator.0)] += d.ratio;
        }
        a
    }
    /// The DOFs driven by an actuator.
    pub fn dofs_of(&self, actuator: ActuatorId) -> impl Iterator<Item = DofId> + '_ {
        self.drives
            .iter()
            .enumerate()
            .filter(move |(_, d)| d.actuator == actuator)
            .map(|(i, _)| DofId(i))
    }
}

/// Where a model came from, for messages.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ModelSource {
    Builtin(String),
    File(std::path::PathBuf),
    Memory,
}

/// An immutable hand description. Build with [`HandModel::new`] (or a loader), read through
/// the accessors ([`HandModel::links`], [`HandModel::joints`], ...).
///
/// The fields are private so that a built model always satisfies the checks of
/// [`HandModel::new`]; to change a model, edit its [`ModelParts`] and build again. Every built
/// model carries a [`HandModel::stamp`] that its clones share, which lets compiled data (the
/// kinematic program) recognise the model it was built for with one comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HandModel {
    pub(crate) name: String,
    pub(crate) source: ModelSource,
    /// Links in topological order; `links[0]` is the root (hand frame H).
    pub(crate) links: Vec<Link>,
    /// Joints in topological order (fixed joints included).
    pub(crate) joints: Vec<Joint>,
    /// For each DOF, the joint that owns it.
    pub(crate) dofs: Vec<JointId>,
    pub(crate) actuators: Vec<Actuator>,
    pub(crate) coupling: Coupling,
    pub(crate) fingers: Vec<Finger>,
    /// Non-fatal problems found while loading (missing meshes, guessed values).
    pub(crate) warnings: Vec<ModelWarning>,
    #[serde(skip)]
    pub(crate) stamp: ModelStamp,
}

/// The identity of one built model value: unique per [`HandModel::new`], shared by clones. It
/// takes no part in equality (two models built from the same parts are equal).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ModelStamp(pub(crate) u64);

impl ModelStamp {
    /// A stamp no other model has.
    pub(crate) fn fresh() -> Self {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        ModelStamp(NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed))
    }
}

impl PartialEq for ModelStamp {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The unchecked parts of a model, as a loader assembles them. Links and joints may be in any
/// order; names must be unique. Fingers refer to links and joints by name.
#[derive(Clone, Debug, Default)]
pub struct ModelParts {
    pub name: String,
    pub links: Vec<Link>,
    /// Joints; `parent`/`child`/`dof` fields are ignored, the names below are used instead.
    pub joints: Vec<(Joint, String, String)>,
    pub actuators: Vec<Actuator>,
    /// For each movable joint by name: its drive (actuator by name, ratio, offset).
    pub drives: Vec<(String, String, f64, f64)>,
    pub fingers: Vec<FingerParts>,
    pub warnings: Vec<ModelWarning>,
}

/// A finger as a loader describes it, by names.
#[derive(Clone, Debug)]
pub struct FingerParts {
    pub name: String,
    pub role: FingerRole,
    pub base_link: String,
    pub tip_link: String,
    pub pad_radius: Option<f64>,
    /// (landmark name, link name, point in link frame)
    pub landmarks: Vec<(String, String, Point3<f64>)>,
}

impl HandModel {
    /// Checks the parts and builds the model: unique names, one root, every joint's parent and
    /// child exist, no cycles, finite numbers, `lower <= upper`, every movable joint driven by a
    /// known actuator, fingers are chains. Errors name the element and the problem; `source` is
    /// used in messages.
    pub fn new(parts: ModelParts, source: ModelSource) -> Result<HandModel, ModelError> {
        crate::model::build::build(parts, source)
    }

    /// The identity of this model value: unique to each built model, shared by its clones
    /// (models are immutable, so equal stamps mean equal models).
    pub fn stamp(&self) -> u64 {
        self.stamp.0
    }
    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Where the model came from.
    pub fn source(&self) -> &ModelSource {
        &self.source
    }
    /// Links in topological order; `links()[0]` is the root (hand frame H).
    pub fn links(&self) -> &[Link] {
        &self.links
    }
    /// Joints in topological order (fixed joints included).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// For each DOF, the joint that owns it.
    pub fn dofs(&self) -> &[JointId] {
        &self.dofs
    }
    /// The actuators, in actuator order.
    pub fn actuators(&self) -> &[Actuator] {
        &self.actuators
    }
    /// The map from actuator positions to joint positions.
    pub fn coupling(&self) -> &Coupling {
        &self.coupling
    }
    /// The fingers.
    pub fn fingers(&self) -> &[Finger] {
        &self.fingers
    }
    /// Non-fatal problems found while loading.
    pub fn warnings(&self) -> &[ModelWarning] {
        &self.warnings
    }
    /// A link by id.
    ///
    /// # Panics
    /// If `id` is not a link of this model.
    pub fn link(&self, id: LinkId) -> &Link {
        &self.links[id.0]
    }
    /// A joint by id.
    ///
    /// # Panics
    /// If `id` is not a joint of this model.
    pub fn joint(&self, id: JointId) -> &Joint {
        &self.joints[id.0]
    }
    /// An actuator by id.
    ///
    /// # Panics
    /// If `id` is not an actuator of this model.
    pub fn actuator(&self, id: ActuatorId) -> &Actuator {
        &self.actuators[id.0]
    }

    /// Number of degrees of freedom (movable joints).
    pub fn dof_count(&self) -> usize {
        self.dofs.len()
    }
    /// Number of actuators.
    pub fn actuator_count(&self) -> usize {
        self.actuators.len()
    }
    /// The root link (hand frame H).
    pub fn root(&self) -> LinkId {
        LinkId(0)
    }
    /// A link by name.
    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        self.links.iter().position(|l| l.name == name).map(LinkId)
    }
    /// A joint by name.
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|j| j.name == name).map(JointId)
    }
    /// The DOF of a movable joint by name.
    pub fn dof_id(&self, joint_name: &str) -> Option<DofId> {
        self.joint_id(joint_name).and_then(|j| self.joints[j.0].dof)
    }
    /// An actuator by name.
    pub fn actuator_id(&self, name: &str) -> Option<ActuatorId> {
        self.actuators
            .iter()
            .position(|a| a.name == name)
            .map(ActuatorId)
    }
    /// A finger by role (the first one with that role).
    pub fn finger(&self, role: FingerRole) -> Option<&Finger> {
        self.fingers.iter().find(|f| f.role == role)
    }
    /// A finger by name.
    pub fn finger_by_name(&self, name: &str) -> Option<&Finger> {
        self.fingers.iter().find(|f| f.name == name)
    }
    /// The joint owning a DOF.
    pub fn dof_joint(&self, dof: DofId) -> &Joint {
        &self.joints[self.dofs[dof.0].0]
    }
    /// Names of the DOFs, in DOF order.
    pub fn dof_names(&self) -> Vec<&str> {
        self.dofs
            .iter()
            .map(|j| self.joints[j.0].name.as_str())
            .collect()
    }
    /// Joint position limits, in DOF order.
    pub fn joint_limits(&self) -> Vec<JointLimits> {
        self.dofs.iter().map(|j| self.joints[j.0].limits).collect()
    }
    /// All-zero joint positions.
    pub fn zero_joints(&self) -> JointVector {
        JointVector::zeros(self.dof_count())
    }
    /// All-zero actuator positions.
    pub fn zero_actuators(&self) -> ActuatorVector {
        ActuatorVector::zeros(self.actuator_count())
    }
    /// Joint positions for actuator positions, through the coupling.
    pub fn joints_from_actuators(&self, u: &ActuatorVector) -> JointVector {
        self.coupling.joint_positions(u)
    }
    /// The chain of joints (movable and fixed) from the root to `link`, root first.
    pub fn joint_path(&self, link: LinkId) -> Vec<JointId> {
        let mut path = Vec::new();
        let mut cur = link;
        while let Some(j) = self.links[cur.0].parent_joint {
            path.push(j);
            cur = self.joints[j.0].parent;
        }
        path.reverse();
        path
    }
    /// The movable joints' DOFs on the path from the root to `link`, root first.
    pub fn dof_path(&self, link: LinkId) -> Vec<DofId> {
        self.joint_path(link)
            .into_iter()
            .filter_map(|j| self.joints[j.0].dof)
            .collect()
    }
    /// True when `q` is within every joint's limits (with a tolerance).
    pub fn within_limits(&self, q: &JointVector, tol: f64) -> bool {
        q.len() == self.dof_count()
            && self
                .dofs
                .iter()
                .enumerate()
                .all(|(i, j)| self.joints[j.0].limits.contains(q[i], tol))
    }
}

pub(crate) mod build;
