//! A small writer of binary glTF 2.0 (`.glb`) for the content the project makes: meshes
//! (optionally skinned), metallic-roughness materials with embedded PNG textures, nodes with
//! extras, skins, animations and `KHR_lights_punctual` point lights.
//!
//! Output is deterministic: JSON objects are written with sorted keys (serde_json's map), and
//! nothing depends on time, addresses or hash order. Accessors carry the `min`/`max` the
//! validator expects for positions and animation inputs.

use std::collections::BTreeSet;

use serde_json::{json, Value};

/// A mesh primitive's data in glTF's conventions (CCW front faces, UV origin at the top left).
#[derive(Clone, Debug, Default)]
pub struct PrimitiveData {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub uvs: Vec<[f32; 2]>,
    /// Four joints (indices into the skin's joint list) and weights per vertex, for skinned
    /// meshes; empty otherwise.
    pub joints: Vec<[u16; 4]>,
    pub weights: Vec<[f32; 4]>,
    pub indices: Vec<u32>,
    /// Morph targets: a position displacement per vertex for each.
    pub morph_positions: Vec<Vec<[f32; 3]>>,
}

impl PrimitiveData {
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// Appends another primitive's vertices and triangles.
    pub fn append(&mut self, other: &PrimitiveData) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.uvs.extend_from_slice(&other.uvs);
        self.joints.extend_from_slice(&other.joints);
        self.weights.extend_from_slice(&other.weights);
        assert!(self.morph_positions.is_empty() && other.morph_positions.is_empty(), "morph targets do not merge");
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }
}

/// A metallic-roughness material.
#[derive(Clone, Debug)]
pub struct MaterialDesc {
    pub name: String,
    pub base_color: [f32; 4],
    pub metallic: f32,
    pub roughness: f32,
    pub base_color_texture: Option<usize>,
    /// One texture holding occlusion (R), roughness (G) and metallic (B), used as both the
    /// metallic-roughness and the occlusion texture.
    pub orm_texture: Option<usize>,
    pub normal_texture: Option<usize>,
    pub normal_scale: f32,
    pub emissive: [f32; 3],
    /// KHR_materials_emissive_strength (1 leaves it out).
    pub emissive_strength: f32,
    pub double_sided: bool,
}

impl MaterialDesc {
    pub fn plain(name: &str, base_color: [f32; 3], metallic: f32, roughness: f32) -> MaterialDesc {
        MaterialDesc {
            name: name.into(),
            base_color: [base_color[0], base_color[1], base_color[2], 1.0],
            metallic,
            roughness,
            base_color_texture: None,
            orm_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            emissive: [0.0; 3],
            emissive_strength: 1.0,
            double_sided: false,
        }
    }
}

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;

#[derive(Default)]
pub struct GltfWriter {
    bin: Vec<u8>,
    buffer_views: Vec<Value>,
    accessors: Vec<Value>,
    images: Vec<Value>,
    samplers: Vec<Value>,
    textures: Vec<Value>,
    materials: Vec<Value>,
    meshes: Vec<Value>,
    nodes: Vec<Value>,
    skins: Vec<Value>,
    animations: Vec<Value>,
    lights: Vec<Value>,
    extensions_used: BTreeSet<&'static str>,
    /// Per material: whether it has a normal map (its primitives then get tangents).
    normal_mapped: Vec<bool>,
}

impl GltfWriter {
    pub fn new() -> GltfWriter {
        GltfWriter::default()
    }

    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut v = json!({ "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len() });
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.buffer_views.push(v);
        self.buffer_views.len() - 1
    }

    /// A float accessor of `N` components per element (`SCALAR`, `VEC2`, ... `MAT4`).
    fn floats<const N: usize>(&mut self, data: &[[f32; N]], ty: &str, target: Option<u32>, bounds: bool) -> usize {
        let bytes: Vec<u8> = data.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        let mut a = json!({ "bufferView": view, "componentType": FLOAT, "count": data.len(), "type": ty });
        if bounds && !data.is_empty() {
            let mut min = [f32::INFINITY; N];
            let mut max = [f32::NEG_INFINITY; N];
            for e in data {
                for i in 0..N {
                    min[i] = min[i].min(e[i]);
                    max[i] = max[i].max(e[i]);
                }
            }
            a["min"] = json!(min.to_vec());
            a["max"] = json!(max.to_vec());
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// Embeds a PNG image and makes a texture of it with a repeating, trilinear sampler.
    pub fn png_texture(&mut self, name: &str, png: &[u8]) -> usize {
        let view = self.view(png, None);
        self.images.push(json!({ "name": name, "bufferView": view, "mimeType": "image/png" }));
        if self.samplers.is_empty() {
            // LINEAR, LINEAR_MIPMAP_LINEAR, REPEAT both ways.
            self.samplers.push(json!({ "magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497 }));
        }
        self.textures.push(json!({ "name": name, "sampler": 0, "source": self.images.len() - 1 }));
        self.textures.len() - 1
    }

    pub fn material(&mut self, m: &MaterialDesc) -> usize {
        let mut pbr = json!({
            "baseColorFactor": m.base_color.to_vec(),
            "metallicFactor": m.metallic,
            "roughnessFactor": m.roughness,
        });
        if let Some(t) = m.base_color_texture {
            pbr["baseColorTexture"] = json!({ "index": t });
        }
        if let Some(t) = m.orm_texture {
            pbr["metallicRoughnessTexture"] = json!({ "index": t });
        }
        let mut v = json!({ "name": m.name, "pbrMetallicRoughness": pbr });
        if let Some(t) = m.orm_texture {
            v["occlusionTexture"] = json!({ "index": t });
        }
        if let Some(t) = m.normal_texture {
            v["normalTexture"] = json!({ "index": t, "scale": m.normal_scale });
        }
        if m.emissive != [0.0; 3] {
            v["emissiveFactor"] = json!(m.emissive.to_vec());
            if m.emissive_strength != 1.0 {
                self.extensions_used.insert("KHR_materials_emissive_strength");
                v["extensions"] =
                    json!({ "KHR_materials_emissive_strength": { "emissiveStrength": m.emissive_strength } });
            }
        }
        if m.double_sided {
            v["doubleSided"] = json!(true);
        }
        self.materials.push(v);
        self.normal_mapped.push(m.normal_texture.is_some());
        self.materials.len() - 1
    }

    /// A mesh of one primitive per (data, material) pair; empty primitives are left out.
    pub fn mesh(&mut self, name: &str, primitives: &[(&PrimitiveData, usize)]) -> usize {
        let mut prims = Vec::new();
        for (p, material) in primitives {
            if p.is_empty() {
                continue;
            }
            assert_eq!(p.positions.len(), p.normals.len(), "{name}: normals per vertex");
            assert_eq!(p.positions.len(), p.uvs.len(), "{name}: UVs per vertex");
            let pos = self.floats(&p.positions, "VEC3", Some(ARRAY_BUFFER), true);
            let nrm = self.floats(&p.normals, "VEC3", Some(ARRAY_BUFFER), false);
            let uv = self.floats(&p.uvs, "VEC2", Some(ARRAY_BUFFER), false);
            let mut attributes = json!({ "POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv });
            // Tangents for normal-mapped materials, made here with MikkTSpace (as a loader
            // would) so that every program reads the same tangent space.
            if self.normal_mapped.get(*material).copied().unwrap_or(false) {
                let tangents = tangents_of(p);
                attributes["TANGENT"] = json!(self.floats(&tangents, "VEC4", Some(ARRAY_BUFFER), false));
            }
            if !p.joints.is_empty() {
                assert_eq!(p.positions.len(), p.joints.len(), "{name}: joints per vertex");
                assert_eq!(p.positions.len(), p.weights.len(), "{name}: weights per vertex");
                let bytes: Vec<u8> = p.joints.iter().flatten().flat_map(|j| j.to_le_bytes()).collect();
                let view = self.view(&bytes, Some(ARRAY_BUFFER));
                self.accessors.push(
                    json!({ "bufferView": view, "componentType": UNSIGNED_SHORT, "count": p.joints.len(), "type": "VEC4" }),
                );
                attributes["JOINTS_0"] = json!(self.accessors.len() - 1);
                attributes["WEIGHTS_0"] = json!(self.floats(&p.weights, "VEC4", Some(ARRAY_BUFFER), false));
            }
            let bytes: Vec<u8> = p.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
            let view = self.view(&bytes, Some(ELEMENT_ARRAY_BUFFER));
            self.accessors.push(
                json!({ "bufferView": view, "componentType": UNSIGNED_INT, "count": p.indices.len(), "type": "SCALAR" }),
            );
            let indices = self.accessors.len() - 1;
            let mut prim = json!({ "attributes": attributes, "indices": indices, "material": material });
            if !p.morph_positions.is_empty() {
                let targets: Vec<Value> = p
                    .morph_positions
                    .iter()
                    .map(|d| json!({ "POSITION": self.floats(d, "VEC3", Some(ARRAY_BUFFER), true) }))
                    .collect();
                prim["targets"] = json!(targets);
            }
            prims.push(prim);
        }
        self.meshes.push(json!({ "name": name, "primitives": prims }));
        self.meshes.len() - 1
    }

    /// Sets a mesh's default morph target weights.
    pub fn set_mesh_weights(&mut self, mesh: usize, weights: &[f32]) {
        self.meshes[mesh]["weights"] = json!(weights);
    }

    /// Adds a node (a JSON object: name, mesh, children, translation, extras...).
    pub fn node(&mut self, node: Value) -> usize {
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    pub fn set_children(&mut self, node: usize, children: &[usize]) {
        if !children.is_empty() {
            self.nodes[node]["children"] = json!(children);
        }
    }

    /// A point light (KHR_lights_punctual): colour linear RGB, intensity in candela, range in m.
    pub fn point_light(&mut self, name: &str, color: [f32; 3], intensity: f32, range: f32) -> usize {
        self.extensions_used.insert("KHR_lights_punctual");
        self.lights.push(json!({
            "name": name, "type": "point", "color": color.to_vec(), "intensity": intensity, "range": range
        }));
        self.lights.len() - 1
    }

    /// A skin: its joint nodes and their inverse bind matrices (column-major).
    pub fn skin(&mut self, name: &str, joints: &[usize], inverse_bind: &[[f32; 16]], skeleton: usize) -> usize {
        let ibm = self.floats(inverse_bind, "MAT4", None, false);
        self.skins.push(json!({ "name": name, "joints": joints, "inverseBindMatrices": ibm, "skeleton": skeleton }));
        self.skins.len() - 1
    }

    /// An animation: channels of (node, path, key times, values), all linearly interpolated.
    pub fn animation(&mut self, name: &str, channels: &[AnimChannel]) -> usize {
        let mut samplers = Vec::new();
        let mut chans = Vec::new();
        for c in channels {
            let input = self.floats(&c.times.iter().map(|t| [*t]).collect::<Vec<_>>(), "SCALAR", None, true);
            let output = match &c.values {
                AnimValues::Translation(v) | AnimValues::Scale(v) => self.floats(v, "VEC3", None, false),
                AnimValues::Rotation(v) => self.floats(v, "VEC4", None, false),
                AnimValues::Weights(v) => {
                    self.floats(&v.iter().map(|w| [*w]).collect::<Vec<_>>(), "SCALAR", None, false)
                }
            };
            samplers.push(json!({ "input": input, "output": output, "interpolation": "LINEAR" }));
            let path = match c.values {
                AnimValues::Translation(_) => "translation",
                AnimValues::Rotation(_) => "rotation",
                AnimValues::Scale(_) => "scale",
                AnimValues::Weights(_) => "weights",
            };
            chans.push(json!({ "sampler": samplers.len() - 1, "target": { "node": c.node, "path": path } }));
        }
        self.animations.push(json!({ "name": name, "samplers": samplers, "channels": chans }));
        self.animations.len() - 1
    }

    /// The finished file as GLB bytes, with `roots` as the one scene's root nodes.
    pub fn finish(self, scene_name: &str, roots: &[usize]) -> Vec<u8> {
        let mut doc = json!({
            "asset": { "version": "2.0", "generator": "yamidama bake" },
            "scene": 0,
            "scenes": [{ "name": scene_name, "nodes": roots }],
            "nodes": self.nodes,
            "meshes": self.meshes,
            "accessors": self.accessors,
            "bufferViews": self.buffer_views,
            "buffers": [{ "byteLength": self.bin.len() }],
        });
        let put = |doc: &mut Value, key: &str, v: Vec<Value>| {
            if !v.is_empty() {
                doc[key] = Value::Array(v);
            }
        };
        put(&mut doc, "materials", self.materials);
        put(&mut doc, "textures", self.textures);
        put(&mut doc, "images", self.images);
        put(&mut doc, "samplers", self.samplers);
        put(&mut doc, "skins", self.skins);
        put(&mut doc, "animations", self.animations);
        if !self.lights.is_empty() {
            doc["extensions"] = json!({ "KHR_lights_punctual": { "lights": self.lights } });
        }
        if !self.extensions_used.is_empty() {
            doc["extensionsUsed"] = json!(self.extensions_used.iter().collect::<Vec<_>>());
        }
        let mut json_bytes = serde_json::to_vec(&doc).expect("JSON values always serialise");
        while !json_bytes.len().is_multiple_of(4) {
            json_bytes.push(b' ');
        }
        let mut bin = self.bin;
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = 12 + 8 + json_bytes.len() + 8 + bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json_bytes);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }
}

fn tangents_of(p: &PrimitiveData) -> Vec<[f32; 4]> {
    use crate::scene::{Mesh, Vertex};
    let mut mesh = Mesh {
        name: String::new(),
        vertices: (0..p.positions.len())
            .map(|i| Vertex {
                position: p.positions[i],
                normal: p.normals[i],
                uv: p.uvs[i],
                uv1: p.uvs[i],
                color: [1.0; 4],
                tangent: [1.0, 0.0, 0.0, 1.0],
            })
            .collect(),
        indices: p.indices.clone(),
        skin: Vec::new(),
        morph_targets: Vec::new(),
    };
    crate::scene::tangents::generate(&mut mesh);
    mesh.vertices.iter().map(|v| v.tangent).collect()
}

pub struct AnimChannel {
    pub node: usize,
    pub times: Vec<f32>,
    pub values: AnimValues,
}

pub enum AnimValues {
    Translation(Vec<[f32; 3]>),
    Rotation(Vec<[f32; 4]>),
    Scale(Vec<[f32; 3]>),
    /// Morph target weights: (keys x targets) values, key-major.
    Weights(Vec<f32>),
}
