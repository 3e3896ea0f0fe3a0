//! Typed vectors: joint space and actuator space are distinct types so that one cannot be passed
//! where the other is meant.
//!
//! A [`JointVector`] has one entry per *movable* joint (the model's degrees of freedom, in
//! [`crate::HandModel::dofs`] order); an [`ActuatorVector`] one entry per actuator. The same types
//! carry positions (rad or m), velocities and efforts (N m or N): the meaning is in the name of the
//! variable or field that holds them.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

macro_rules! typed_vector {
    ($name:ident, $what:literal) => {
        #[doc = concat!("A vector with one entry per ", $what, ".")]
        #[doc = ""]
        #[doc = "Serialised as a plain array of numbers (not nalgebra's `[[values], rows, null]`)."]
        #[derive(Clone, Debug, PartialEq)]
        pub struct $name(DVector<f64>);

        impl Serialize for $name {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                self.0.as_slice().serialize(serializer)
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                Vec::<f64>::deserialize(deserializer).map(Self::from_vec)
            }
        }

        impl $name {
            #[doc = concat!("All zeros, one entry per ", $what, ".")]
            pub fn zeros(len: usize) -> Self {
                Self(DVector::zeros(len))
            }
            /// Wraps values (no copy).
            pub fn from_vec(values: Vec<f64>) -> Self {
                Self(DVector::from_vec(values))
            }
            /// Copies values from a slice.
            pub fn from_slice(values: &[f64]) -> Self {
                Self(DVector::from_column_slice(values))
            }
            /// Wraps an nalgebra vector.
            pub fn from_dvector(values: DVector<f64>) -> Self {
                Self(values)
            }
            /// Number of entries.
            pub fn len(&self) -> usize {
                self.0.len()
            }
            /// True when there are no entries.
            pub fn is_empty(&self) -> bool {
                self.0.is_empty()
            }
            /// The values as a slice.
            pub fn as_slice(&self) -> &[f64] {
                self.0.as_slice()
            }
            /// The values as a mutable slice.
            pub fn as_mut_slice(&mut self) -> &mut [f64] {
                self.0.as_mut_slice()
            }
            /// The underlying nalgebra vector.
            pub fn as_dvector(&self) -> &DVector<f64> {
                &self.0
            }
            /// The underlying nalgebra vector, mutably.
            pub fn as_dvector_mut(&mut self) -> &mut DVector<f64> {
                &mut self.0
            }
            /// Unwraps into the nalgebra vector.
            pub fn into_dvector(self) -> DVector<f64> {
                self.0
            }
        }

        impl std::ops::Index<usize> for $name {
            type Output = f64;
            fn index(&self, i: usize) -> &f64 {
                &self.0[i]
            }
        }

        impl std::ops::IndexMut<usize> for $name {
            fn index_mut(&mut self, i: usize) -> &mut f64 {
                &mut self.0[i]
            }
        }
    };
}

typed_vector!(JointVector, "movable joint (degree of freedom)");
typed_vector!(ActuatorVector, "actuator");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_vectors_are_plain_json_arrays_and_read_back() {
        let q = JointVector::from_slice(&[0.5, -1.25, 0.0]);
        let text = serde_json::to_string(&q).unwrap();
        assert_eq!(text, "[0.5,-1.25,0.0]");
        let back: JointVector = serde_json::from_str(&text).unwrap();
        assert_eq!(back, q);
        let u: ActuatorVector = serde_json::from_str("[]").unwrap();
        assert!(u.is_empty());
        assert!(serde_json::from_str::<ActuatorVector>("[[1.0], 1, null]").is_err());
    }
}
