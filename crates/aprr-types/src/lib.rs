//! Plain shared types of aprr, used by every stage of the pipeline.
//!
//! This crate has no dependencies on purpose: the simulator, perception, mapping, agents, training and
//! evaluation all speak these types, and none of them should pull the others' dependencies in.
//! Units: metres and radians everywhere; yaw is counter-clockwise from the world +x axis.

mod action;
mod category;
mod goal;
mod ids;
mod image;
mod observation;
mod pose;
mod split;

pub use action::Action;
pub use category::{OBJECT_CATEGORIES, ObjectCategory, RECEPTACLE_CATEGORIES, ReceptacleCategory};
pub use goal::Goal;
pub use ids::{EpisodeId, HomeIndex, InstanceId};
pub use image::{DepthImage, RgbImage};
pub use observation::Observation;
pub use pose::{Pose2, wrap_angle};
pub use split::{ParseSplitError, Split};
