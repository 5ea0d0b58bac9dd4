//! What animation is and how it is evaluated, in one place: clips of keyframed channels
//! (`clip.rs`), the poses they give and their blending (`pose.rs`), rigs (a model's node
//! hierarchy with its skins and clips) posed into world transforms and joint matrices
//! (`rig.rs`), and the per-frame evaluation of a scene's rigs into a joint palette and model
//! matrices (`animator.rs`). Pure CPU data that depends on nothing else in the crate: the
//! glTF loader (`assets::gltf_scene`) builds rigs and clips, scenes hold them, the renderer
//! uploads what the animator gives, and the game chooses and blends the poses.

pub mod animator;
pub mod clip;
pub mod pose;
pub mod rig;

pub use animator::{joint_bases, joint_count, Animated, Animator, Posed};
pub use clip::{Channel, Clip, Interpolation, Path};
pub use pose::{blend, unit_rotation, NodePose, Pose};
pub use rig::{DrawAnim, Rig, RigNode, Skin, SkinVertex};
