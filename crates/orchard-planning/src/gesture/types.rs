//! The gesture vocabulary and [`Gesture`], in SI units (rad, m).

use nalgebra::{Point3, Unit, Vector3};
use serde::ser::{SerializeMap, SerializeStruct};
use serde::{Deserialize, Serialize, Serializer};

macro_rules! named_enum {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident => $text:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum $name {
            $($(#[$vmeta])* $variant),+
        }

        impl $name {
            /// The snake_case name, as the file and the JSON output write it.
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

named_enum! {
    /// The orchard task a gesture belongs to (paper section 2.1: gestures are grouped by the
    /// number of fingers and by the task).
    Task {
        /// Fingertip pinches of fruit.
        FruitPinch => "fruit_pinch",
        /// Enveloping grasps of fruit (phalanges and palm).
        FruitGrasp => "fruit_grasp",
        /// Fruit held against the palm.
        PalmGrasp => "palm_grasp",
        /// Grasps of orchard tools (scissors, pruning shears, brushes).
        ToolGrasp => "tool_grasp",
        /// Grasps of branches.
        BranchGrasp => "branch_grasp",
        /// Fine pinches of stalks, leaves, bags and labels.
        FinePinch => "fine_pinch",
    }
}

named_enum! {
    /// Feix's grasp type.
    GraspType {
        Power => "power",
        Precision => "precision",
        Intermediate => "intermediate",
    }
}

named_enum! {
    /// Feix's opposition type: between the pads of thumb and fingers, between the palm and the
    /// fingers, or between the thumb pad and the side of a finger.
    Opposition {
        Pad => "pad",
        Palm => "palm",
        Side => "side",
    }
}

named_enum! {
    /// Feix's thumb position.
    ThumbPosition {
        Abducted => "abducted",
        Adducted => "adducted",
    }
}

named_enum! {
    /// What a finger does in a gesture.
    GestureRole {
        /// The thumb opposing the other fingers.
        Opposer => "opposer",
        /// Presses the object with its fingertip pad.
        Pad => "pad",
        /// Envelops the object with its phalanges.
        Wrap => "wrap",
        /// Offers the radial side of a phalanx (side opposition).
        Side => "side",
        /// An auxiliary contact.
        Support => "support",
        /// Held at its rest posture; must not touch the object.
        NotInvolved => "not_involved",
    }
}

impl GestureRole {
    /// True for every role but [`GestureRole::NotInvolved`].
    pub fn is_involved(self) -> bool {
        self != GestureRole::NotInvolved
    }
}

/// A contact segment of the hand: the hand collision geometry's own type
/// ([`orchard_geometry::Segment`], one home for the concept). The labels: `palm`; per finger
/// `knuckle`, `proximal`, `middle`, `distal` (the links `f_knuckle`, `f_proximal`, `f_middle`,
/// `f_distal` of the model) and `fingertip` (the pad around the fingertip point, at the end of
/// the distal link). For the thumb the model's links play the anatomical roles CMC (`proximal`),
/// MCP (`middle`, the anatomical proximal phalanx) and IP (`distal`).
pub use orchard_geometry::Segment;

named_enum! {
    /// The suggested working orientation of the palm, i.e. the direction of gravity in H
    /// ([`WorkingOrientation::gravity_direction_h`]).
    WorkingOrientation {
        /// Palm facing the ground: gravity along -y_H.
        PalmDown => "palm_down",
        /// Palm vertical with the thumb side (-z_H) on top: gravity along +z_H.
        PalmSide => "palm_side",
        /// Palm facing the sky: gravity along +y_H.
        PalmUp => "palm_up",
    }
}

impl WorkingOrientation {
    /// The unit direction of gravity in the hand frame H.
    pub fn gravity_direction_h(self) -> Unit<Vector3<f64>> {
        Unit::new_unchecked(match self {
            WorkingOrientation::PalmDown => Vector3::new(0.0, -1.0, 0.0),
            WorkingOrientation::PalmSide => Vector3::new(0.0, 0.0, 1.0),
            WorkingOrientation::PalmUp => Vector3::new(0.0, 1.0, 0.0),
        })
    }
}

named_enum! {
    /// How the object is put into the hand before closing (see [`Placement`]).
    Approach {
        /// Between the thumb pad and the opposing fingertip pads.
        PadOpposition => "pad_opposition",
        /// Between the thumb pad and the side of a finger.
        SideOpposition => "side_opposition",
        /// On the palm side, against the palm surface or over the finger bases (the anchor says
        /// where), for the fingers to wrap.
        Palm => "palm",
    }
}

named_enum! {
    /// The shape of an object class.
    ClassShape {
        Sphere => "sphere",
        Cylinder => "cylinder",
        /// The closed handle pair of scissors or shears.
        ToolHandle => "tool_handle",
        /// A thin flat object.
        Plate => "plate",
    }
}

impl ClassShape {
    /// True for the shapes that need an axis in a gesture's placement (all but spheres).
    pub fn needs_axis(self) -> bool {
        self != ClassShape::Sphere
    }
}

named_enum! {
    /// Which dimension an object class's size range is about.
    SizeMeasure {
        Diameter => "diameter",
        Thickness => "thickness",
    }
}

/// An object class that gestures serve, with its size range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectClass {
    pub name: String,
    pub shape: ClassShape,
    pub size: SizeMeasure,
    /// Smallest size, m.
    pub min_size: f64,
    /// Largest size, m.
    pub max_size: f64,
    pub examples: String,
    pub source: String,
}

/// A class of the Feix GRASP taxonomy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FeixClass {
    /// The class name, e.g. `Palmar Pinch`.
    pub class: String,
    /// The class number, 1..=33.
    pub number: u8,
    #[serde(rename = "type")]
    pub grasp_type: GraspType,
}

/// One finger's part in a gesture.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FingerSpec {
    /// The finger's name in the hand model.
    pub finger: String,
    pub role: GestureRole,
    /// The segments expected to touch the object (empty exactly when not involved).
    pub segments: Vec<Segment>,
}

/// An actuator angle, rad.
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorAngle {
    pub actuator: String,
    pub angle: f64,
}

/// A relative closing speed of an actuator (>= 0).
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorSpeed {
    pub actuator: String,
    pub speed: f64,
}

/// Where the object goes before closing. The object's centre in H is
/// `anchor_h + size_factor * (size / 2) * direction_h` ([`Placement::object_center_h`]), where
/// `size` is the object's size in its class's [`SizeMeasure`] (a sphere's diameter, a handle's
/// thickness).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Placement {
    pub approach: Approach,
    /// m, in H.
    pub anchor_h: Point3<f64>,
    pub direction_h: Unit<Vector3<f64>>,
    /// >= 0.
    pub size_factor: f64,
    /// The long axis of a cylinder or tool handle, the normal of a plate; `None` for spheres.
    pub axis_h: Option<Unit<Vector3<f64>>>,
}

impl Placement {
    /// The object's centre in H for an object of `size` (m, in its class's size measure).
    pub fn object_center_h(&self, size: f64) -> Point3<f64> {
        self.anchor_h + self.direction_h.into_inner() * (self.size_factor * 0.5 * size)
    }
}

/// One orchard gesture. Built only by [`crate::gesture::GestureLibrary`], which checks it;
/// [`Gesture::validate_for`] checks it against a hand model.
#[derive(Clone, Debug, PartialEq)]
pub struct Gesture {
    pub(crate) name: String,
    pub(crate) label: String,
    pub(crate) task: Task,
    pub(crate) feix: FeixClass,
    pub(crate) opposition: Opposition,
    pub(crate) thumb: ThumbPosition,
    pub(crate) fingers: Vec<FingerSpec>,
    pub(crate) palm_contact: bool,
    pub(crate) object_class: String,
    pub(crate) orientation: WorkingOrientation,
    pub(crate) preshape: Vec<ActuatorAngle>,
    pub(crate) rest: Vec<ActuatorAngle>,
    pub(crate) synergy: Vec<ActuatorSpeed>,
    pub(crate) placement: Placement,
    pub(crate) reconstruction: String,
    pub(crate) source: String,
    /// The file the gesture came from, for messages.
    pub(crate) origin: String,
}

impl Gesture {
    /// The stable snake_case name.
    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn label(&self) -> &str {
        &self.label
    }
    pub fn task(&self) -> Task {
        self.task
    }
    pub fn feix(&self) -> &FeixClass {
        &self.feix
    }
    pub fn opposition(&self) -> Opposition {
        self.opposition
    }
    pub fn thumb(&self) -> ThumbPosition {
        self.thumb
    }
    /// Every finger's role and expected segments, in file order.
    pub fn fingers(&self) -> &[FingerSpec] {
        &self.fingers
    }
    /// The fingers that take part (role other than `not_involved`), in file order.
    pub fn involved_fingers(&self) -> impl Iterator<Item = &FingerSpec> {
        self.fingers.iter().filter(|f| f.role.is_involved())
    }
    /// True when the object is expected to touch the palm.
    pub fn palm_contact(&self) -> bool {
        self.palm_contact
    }
    /// The name of the object class the gesture serves.
    pub fn object_class(&self) -> &str {
        &self.object_class
    }
    pub fn orientation(&self) -> WorkingOrientation {
        self.orientation
    }
    /// The unit direction of gravity in H for the suggested working orientation.
    pub fn gravity_direction_h(&self) -> Unit<Vector3<f64>> {
        self.orientation.gravity_direction_h()
    }
    /// Preshape angles (rad) of the actuators that drive involved fingers, sorted by actuator
    /// name ([`ResolvedGesture`](super::ResolvedGesture) orders them like the model).
    pub fn preshape(&self) -> &[ActuatorAngle] {
        &self.preshape
    }
    /// Angles (rad) of the other actuators, the posture of the fingers not involved, sorted by
    /// actuator name.
    pub fn rest_posture(&self) -> &[ActuatorAngle] {
        &self.rest
    }
    /// Relative closing speeds (>= 0) as written in the file, sorted by actuator name; actuators
    /// not listed hold still.
    pub fn synergy(&self) -> &[ActuatorSpeed] {
        &self.synergy
    }
    pub fn placement(&self) -> &Placement {
        &self.placement
    }
    /// Why the entry is in the table and how its values were chosen.
    pub fn reconstruction(&self) -> &str {
        &self.reconstruction
    }
    /// Where its classification comes from.
    pub fn source(&self) -> &str {
        &self.source
    }
    /// The file the gesture was read from (for messages).
    pub fn origin(&self) -> &str {
        &self.origin
    }
    /// `gesture "name"`, the element part of located messages.
    pub(crate) fn element(&self) -> String {
        format!("gesture \"{}\"", self.name)
    }
}

/// Serializes `(name, value)` pairs as a JSON object in their order.
struct NamedValues<'a, T>(&'a [T], fn(&T) -> (&str, f64));

impl<T> Serialize for NamedValues<'_, T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for item in self.0 {
            let (k, v) = (self.1)(item);
            m.serialize_entry(k, &v)?;
        }
        m.end()
    }
}

impl Serialize for Gesture {
    /// SI: `preshape` and `rest_posture` in rad, `placement.anchor_h` in m.
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        fn angle(a: &ActuatorAngle) -> (&str, f64) {
            (a.actuator.as_str(), a.angle)
        }
        fn speed(a: &ActuatorSpeed) -> (&str, f64) {
            (a.actuator.as_str(), a.speed)
        }
        let mut st = s.serialize_struct("Gesture", 18)?;
        st.serialize_field("name", &self.name)?;
        st.serialize_field("label", &self.label)?;
        st.serialize_field("task", &self.task)?;
        st.serialize_field("feix", &self.feix)?;
        st.serialize_field("opposition", &self.opposition)?;
        st.serialize_field("thumb", &self.thumb)?;
        st.serialize_field("fingers", &self.fingers)?;
        st.serialize_field("palm_contact", &self.palm_contact)?;
        st.serialize_field("object_class", &self.object_class)?;
        st.serialize_field("orientation", &self.orientation)?;
        st.serialize_field("gravity_direction_h", &self.gravity_direction_h())?;
        st.serialize_field("preshape", &NamedValues(&self.preshape, angle))?;
        st.serialize_field("rest_posture", &NamedValues(&self.rest, angle))?;
        st.serialize_field("synergy", &NamedValues(&self.synergy, speed))?;
        st.serialize_field("placement", &self.placement)?;
        st.serialize_field("reconstruction", &self.reconstruction)?;
        st.serialize_field("source", &self.source)?;
        st.end()
    }
}
