//! Which part of the hand a link is: the palm, or a finger's knuckle, proximal, middle or distal
//! phalanx (the fingertip pad is carved out of the distal phalanx in [`crate::model`]).
//!
//! # Rule (chain position, so it works for any hand, not only the orchard hand)
//! For every finger, the *chain* is the path of links from the finger's base link (exclusive) to
//! its tip link (inclusive). Let `n` be the number of movable joints on the chain and, for a
//! chain link, `k` the number of movable joints from the base up to and including the link's own
//! parent joint (so `k = n` for the link of the last movable joint and for the fixed frames
//! after it, such as the orchard hand's `f_tip` or the Allegro's `xx5`). Then
//! - `k = n` → [`Segment::Distal`] (the body that carries the fingertip pad);
//! - `k = n - 1` → [`Segment::Middle`] when `n >= 3`, [`Segment::Proximal`] when `n = 2`;
//! - `k = n - 2` → [`Segment::Proximal`] when `n >= 3`;
//! - smaller `k`, including `k = 0` (links fixed to the base, like the orchard middle finger's
//!   knuckle, whose swing joint is fixed) → [`Segment::Knuckle`].
//!
//! For the orchard hand (`swing`, `mcp`, `pip`, `dip` movable; the middle finger's `swing`
//! fixed) this gives knuckle, proximal, middle, distal for every finger; for the Allegro hand
//! (`xx1`..`xx4` movable, `xx5` fixed) `xx1` knuckle, `xx2` proximal, `xx3` middle, `xx4` and
//! `xx5` distal; for the Shadow hand's little finger (five joints) the metacarpal and knuckle
//! links are both knuckle.
//!
//! A link off every chain belongs to the finger of its nearest ancestor on a chain, with that
//! ancestor's segment (a sensor frame on a distal phalanx is distal). A link with no ancestor on
//! a chain — the palm, and for hands with an arm the forearm and wrist links — is
//! [`Segment::Palm`], with no finger. A link on the chains of two fingers (a finger tree that
//! branches below the palm) goes to the first of them, with a warning.

use orchard_model::{HandModel, LinkId, ModelWarning};
use serde::{Deserialize, Serialize};

/// The part of the hand a collision object (or contact) lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Segment {
    Palm,
    Knuckle,
    Proximal,
    Middle,
    Distal,
    Fingertip,
}

impl Segment {
    /// The snake_case name, as serde writes it.
    pub fn name(self) -> &'static str {
        match self {
            Segment::Palm => "palm",
            Segment::Knuckle => "knuckle",
            Segment::Proximal => "proximal",
            Segment::Middle => "middle",
            Segment::Distal => "distal",
            Segment::Fingertip => "fingertip",
        }
    }
}

impl std::fmt::Display for Segment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Where a link sits in the hand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LinkLabel {
    /// Index into `model.fingers()`; `None` for the palm and other non-finger links.
    pub finger: Option<usize>,
    /// The segment by the chain-position rule of this module (never `Fingertip`: the pad is a
    /// part of a distal link's geometry, not a link).
    pub segment: Segment,
    /// The rigid body the link belongs to: the nearest link at or above it whose parent joint is
    /// movable, or the root. Links of one body never move relative to each other.
    pub body: LinkId,
}

/// The segment of a chain link from its movable-joint count `k` out of `n` (module rule).
fn chain_segment(k: usize, n: usize) -> Segment {
    if k >= n {
        Segment::Distal
    } else if k + 1 == n {
        if n >= 3 {
            Segment::Middle
        } else {
            Segment::Proximal
        }
    } else if k + 2 == n {
        Segment::Proximal
    } else {
        Segment::Knuckle
    }
}

/// The label of every link (indexed by [`LinkId`]), by the rule of the module docs.
pub(crate) fn label_links(model: &HandModel, warnings: &mut Vec<ModelWarning>) -> Vec<LinkLabel> {
    let n_links = model.links().len();
    let parent_of = |l: usize| -> Option<(usize, bool)> {
        model.links()[l].parent_joint.map(|j| {
            let joint = &model.joints()[j.0];
            (joint.parent.0, joint.kind.is_movable())
        })
    };
    // Rigid bodies: links are in topological order, so a parent's body is known first.
    let mut body = vec![LinkId(0); n_links];
    for l in 0..n_links {
        body[l] = match parent_of(l) {
            None => LinkId(l),
            Some((_, true)) => LinkId(l),
            Some((p, false)) => body[p],
        };
    }
    // Chain links of every finger.
    let mut chain: Vec<Option<(usize, Segment)>> = vec![None; n_links];
    for (fi, finger) in model.fingers().iter().enumerate() {
        let mut path = Vec::new();
        let mut cur = finger.tip_link.0;
        while cur != finger.base_link.0 {
            path.push(cur);
            match parent_of(cur) {
                Some((p, _)) => cur = p,
                None => break, // base not above tip: HandModel::new rules this out
            }
        }
        path.reverse();
        let n = path
            .iter()
            .filter(|&&l| parent_of(l).is_some_and(|(_, m)| m))
            .count();
        let mut k = 0;
        for &l in &path {
            if parent_of(l).is_some_and(|(_, m)| m) {
                k += 1;
            }
            match chain[l] {
                None => chain[l] = Some((fi, chain_segment(k, n))),
                Some((other, _)) => warnings.push(ModelWarning {
                    element: format!("link '{}'", model.links()[l].name),
                    message: format!(
                        "on the chains of fingers '{}' and '{}': labelled as '{}'",
                        model.fingers()[other].name,
                        finger.name,
                        model.fingers()[other].name
                    ),
                }),
            }
        }
    }
    // Every link: its own chain label, else its nearest chain ancestor's, else the palm.
    let mut labels = Vec::with_capacity(n_links);
    for l in 0..n_links {
        let (finger, segment) = match chain[l] {
            Some((f, s)) => (Some(f), s),
            None => match parent_of(l) {
                Some((p, _)) => {
                    let parent: &LinkLabel = &labels[p];
                    (parent.finger, parent.segment)
                }
                None => (None, Segment::Palm),
            },
        };
        labels.push(LinkLabel {
            finger,
            segment,
            body: body[l],
        });
    }
    labels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_positions_name_the_phalanges_from_the_distal_end() {
        assert_eq!(chain_segment(4, 4), Segment::Distal);
        assert_eq!(chain_segment(3, 4), Segment::Middle);
        assert_eq!(chain_segment(2, 4), Segment::Proximal);
        assert_eq!(chain_segment(1, 4), Segment::Knuckle);
        assert_eq!(chain_segment(0, 3), Segment::Knuckle);
        assert_eq!(chain_segment(1, 2), Segment::Proximal);
        assert_eq!(chain_segment(2, 2), Segment::Distal);
        assert_eq!(chain_segment(1, 1), Segment::Distal);
    }
}
