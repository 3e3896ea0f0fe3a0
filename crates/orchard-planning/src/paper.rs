//! The paper's test objects used as defaults (the fruit of `grasp pinch`, the fruit of the
//! `hertz` command), read from the object library (`data/objects.toml`, through
//! [`orchard_object::builtin_object`]): the library is the one home of their size and mass,
//! with the sources; this module only names which entry each default is.

use orchard_object::{builtin_object, Object, Shape};

use crate::error::PlanningError;

/// The library entry of the pinch's default fruit: the large citrus of Table 2 ("three fingers
/// pinch", D 61 mm, 138 g).
pub const PINCH_DEFAULT_OBJECT: &str = "large_citrus_61";

/// The library entry of the default fruit of a single Hertz contact: the navel orange of
/// section 5.2 (Table 3, 79 x 71 mm, 234 g), taken at its larger radius.
pub const HERTZ_DEFAULT_OBJECT: &str = "navel_orange";

/// Size and mass of a round fruit of the object library, SI.
#[derive(Clone, Debug, PartialEq)]
pub struct RoundFruit {
    /// The library name.
    pub name: String,
    /// The largest diameter, m (a sphere's diameter, twice an ellipsoid's largest semi-axis).
    pub diameter: f64,
    /// The mass, kg.
    pub mass: f64,
}

impl RoundFruit {
    /// Size and mass of `object`, which must be a sphere or an ellipsoid with a mass.
    pub fn of(object: &Object) -> Result<Self, PlanningError> {
        let field = |what: &str| format!("object '{}'.{what}", object.name());
        let diameter = match object.shape() {
            Some(Shape::Sphere { radius }) => 2.0 * radius,
            Some(Shape::Ellipsoid { semi_axes }) => 2.0 * semi_axes.max(),
            Some(other) => {
                return Err(PlanningError::invalid(
                    field("shape"),
                    format!(
                        "a round fruit must be a sphere or an ellipsoid, got {}",
                        other.kind()
                    ),
                ))
            }
            None => {
                return Err(PlanningError::invalid(
                    field("shape"),
                    "a round fruit needs a shape",
                ))
            }
        };
        let mass = object
            .mass()
            .ok_or_else(|| PlanningError::invalid(field("mass"), "a round fruit needs a mass"))?;
        Ok(RoundFruit {
            name: object.name().to_string(),
            diameter,
            mass,
        })
    }

    /// The library entry `name` ([`orchard_object::builtin_object`]).
    pub fn builtin(name: &str) -> Result<Self, PlanningError> {
        let object =
            builtin_object(name).map_err(|e| PlanningError::invalid("object", e.to_string()))?;
        Self::of(&object)
    }
}

/// The pinch's default fruit ([`PINCH_DEFAULT_OBJECT`]).
pub fn pinch_default_fruit() -> Result<RoundFruit, PlanningError> {
    RoundFruit::builtin(PINCH_DEFAULT_OBJECT)
}

/// The default fruit of a single Hertz contact ([`HERTZ_DEFAULT_OBJECT`]); its contact radius
/// is half its [`RoundFruit::diameter`].
pub fn hertz_default_fruit() -> Result<RoundFruit, PlanningError> {
    RoundFruit::builtin(HERTZ_DEFAULT_OBJECT)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The defaults are the paper's numbers (Table 2: D 61 mm, 138 g; section 5.2: long
    /// diameter 79 mm, 234 g), here written independently of the data file.
    #[test]
    fn defaults_read_from_the_object_library_are_the_papers_fruit() {
        let pinch = pinch_default_fruit().unwrap();
        assert!((pinch.diameter - 0.061).abs() < 1e-12, "{pinch:?}");
        assert!((pinch.mass - 0.138).abs() < 1e-12, "{pinch:?}");
        let navel = hertz_default_fruit().unwrap();
        assert!((navel.diameter - 0.079).abs() < 1e-12, "{navel:?}");
        assert!((navel.mass - 0.234).abs() < 1e-12, "{navel:?}");
    }

    #[test]
    fn a_fruit_that_is_not_round_is_an_error_naming_the_shape() {
        let e = RoundFruit::builtin("scissors").unwrap_err().to_string();
        assert!(e.contains("scissors") && e.contains("shape"), "{e}");
        let e = RoundFruit::builtin("no_such_fruit")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no_such_fruit"), "{e}");
    }
}
