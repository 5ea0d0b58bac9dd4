//! What a glTF file gives animation (`anim`): the node hierarchy in its rest state, the skins
//! (joints and inverse bind matrices) and every animation as a clip of checked channels.

use std::path::Path;

use glam::{Mat4, Vec3};

use crate::anim::{Channel, Clip, Interpolation, Path as ChannelPath, Rig, RigNode, Skin};

/// The file's node hierarchy in its rest state, its skins and its clips.
pub(super) fn build_rig(doc: &gltf::Document, buffers: &[gltf::buffer::Data], path: &Path) -> Result<Rig, String> {
    let mut nodes: Vec<RigNode> = doc
        .nodes()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            RigNode {
                parent: None,
                translation: Vec3::from(t),
                rotation: glam::Quat::from_array(r).normalize(),
                scale: Vec3::from(s),
            }
        })
        .collect();
    for n in doc.nodes() {
        for c in n.children() {
            nodes[c.index()].parent = Some(n.index());
        }
    }
    if nodes.iter().any(|n| !(n.translation.is_finite() && n.rotation.is_finite() && n.scale.is_finite())) {
        return Err("a node's transform is not finite".into());
    }
    let mut skins = Vec::new();
    for skin in doc.skins() {
        let joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
        if joints.is_empty() {
            return Err(format!("skin {} has no joints", skin.index()));
        }
        let reader = skin.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
        let inverse_bind: Vec<Mat4> = match reader.read_inverse_bind_matrices() {
            Some(m) => m.map(|m| Mat4::from_cols_array_2d(&m)).collect(),
            None => vec![Mat4::IDENTITY; joints.len()],
        };
        if inverse_bind.len() < joints.len() || !inverse_bind.iter().all(|m| m.is_finite()) {
            return Err(format!("skin {}: inverse bind matrices missing or not finite", skin.index()));
        }
        skins.push(Skin { joints, inverse_bind: inverse_bind[..skin.joints().count()].to_vec() });
    }
    let clips = clips(doc, buffers)?;
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    Ok(Rig { name, nodes, skins, clips: std::sync::Arc::new(clips), placement: Mat4::IDENTITY })
}

/// Every animation of a glTF document as a clip (named "animation N" when unnamed).
pub(super) fn clips(doc: &gltf::Document, buffers: &[gltf::buffer::Data]) -> Result<Vec<Clip>, String> {
    use gltf::animation::util::ReadOutputs;
    let mut clips = Vec::new();
    for anim in doc.animations() {
        let name = anim.name().map(str::to_owned).unwrap_or_else(|| format!("animation {}", anim.index()));
        let mut channels = Vec::new();
        for ch in anim.channels() {
            // Keyframe times from an accessor without data are all zero: not a playable
            // channel, though the file is valid. Skip it.
            let zeros = |a: gltf::Accessor<'_>| {
                a.view().and_then(|v| v.name().map(str::to_owned)).as_deref()
                    == Some(crate::assets::gltf_prepass::ZERO_VIEW_NAME)
            };
            if zeros(ch.sampler().input()) && ch.sampler().input().sparse().is_none() {
                log::warn!("animation '{name}' channel {}: keyframe times have no data; skipped", ch.index());
                continue;
            }
            let reader = ch.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let where_ = || format!("animation '{name}' channel {}", ch.index());
            let times: Vec<f32> =
                reader.read_inputs().ok_or_else(|| format!("{}: no keyframe times", where_()))?.collect();
            let interpolation = match ch.sampler().interpolation() {
                gltf::animation::Interpolation::Step => Interpolation::Step,
                gltf::animation::Interpolation::Linear => Interpolation::Linear,
                gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
            };
            let (path, values): (ChannelPath, Vec<f32>) =
                match reader.read_outputs().ok_or_else(|| format!("{}: no values", where_()))? {
                    ReadOutputs::Translations(v) => (ChannelPath::Translation, v.flatten().collect()),
                    ReadOutputs::Rotations(v) => (ChannelPath::Rotation, v.into_f32().flatten().collect()),
                    ReadOutputs::Scales(v) => (ChannelPath::Scale, v.flatten().collect()),
                    ReadOutputs::MorphTargetWeights(v) => {
                        let values: Vec<f32> = v.into_f32().collect();
                        let keys = times.len() * if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
                        let per = values.len().checked_div(keys).unwrap_or(0);
                        (ChannelPath::Weights(per.max(1)), values)
                    }
                };
            let channel = Channel { node: ch.target().node().index(), path, interpolation, times, values };
            channel.validate().map_err(|e| format!("{}: {e}", where_()))?;
            channels.push(channel);
        }
        let duration = channels.iter().filter_map(|c| c.times.last().copied()).fold(0.0, f32::max);
        clips.push(Clip { name, duration, channels });
    }
    Ok(clips)
}
