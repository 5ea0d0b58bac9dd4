//! A small SPIR-V reader: which descriptor bindings and push constants a shader declares,
//! and the member offsets of its blocks. The layouts in Rust are written by hand; the test
//! `shader_layouts` uses this to prove they match the shaders.

use std::collections::HashMap;

use ash::vk;

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReflectedBinding {
    pub set: u32,
    pub binding: u32,
    pub ty: vk::DescriptorType,
    pub count: u32,
    pub name: String,
}

#[derive(Clone, Debug, Default)]
pub struct Reflection {
    pub stage: vk::ShaderStageFlags,
    pub bindings: Vec<ReflectedBinding>,
    /// Size in bytes of the push-constant block (end of its last member), if any.
    pub push_constant_size: Option<u32>,
    /// Block type name -> (member name, byte offset) in declaration order.
    pub blocks: HashMap<String, Vec<(String, u32)>>,
    /// The stage's inputs and outputs by location (built-ins aside), sorted: what the
    /// pipeline's vertex input state and attachments were made for.
    pub interface: Vec<InterfaceVariable>,
    /// A compute shader's workgroup size as declared (specialisation constants may override
    /// it at pipeline creation): what its dispatches were counted for.
    pub local_size: Option<[u32; 3]>,
}

/// An input or output variable with a location.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct InterfaceVariable {
    pub output: bool,
    pub location: u32,
    /// Its type's shape, e.g. `vec4<4 bytes>` (int and float of one size read the same), with
    /// its component and `flat` / `noperspective` when declared.
    pub shape: String,
}

// Opcodes and enumerants from the SPIR-V specification.
const OP_NAME: u32 = 5;
const OP_MEMBER_NAME: u32 = 6;
const OP_ENTRY_POINT: u32 = 15;
const OP_EXECUTION_MODE: u32 = 16;
const OP_TYPE_INT: u32 = 21;
const OP_TYPE_FLOAT: u32 = 22;
const OP_TYPE_VECTOR: u32 = 23;
const OP_TYPE_MATRIX: u32 = 24;
const OP_TYPE_IMAGE: u32 = 25;
const OP_TYPE_SAMPLER: u32 = 26;
const OP_TYPE_SAMPLED_IMAGE: u32 = 27;
const OP_TYPE_ARRAY: u32 = 28;
const OP_TYPE_RUNTIME_ARRAY: u32 = 29;
const OP_TYPE_STRUCT: u32 = 30;
const OP_TYPE_POINTER: u32 = 32;
const OP_CONSTANT: u32 = 43;
const OP_VARIABLE: u32 = 59;
const OP_DECORATE: u32 = 71;
const OP_MEMBER_DECORATE: u32 = 72;

const MODE_LOCAL_SIZE: u32 = 17;

const DEC_BLOCK: u32 = 2;
const DEC_BUFFER_BLOCK: u32 = 3;
const DEC_MATRIX_STRIDE: u32 = 7;
const DEC_BINDING: u32 = 33;
const DEC_DESCRIPTOR_SET: u32 = 34;
const DEC_NO_PERSPECTIVE: u32 = 13;
const DEC_FLAT: u32 = 14;
const DEC_LOCATION: u32 = 30;
const DEC_COMPONENT: u32 = 31;
const DEC_OFFSET: u32 = 35;

const SC_UNIFORM_CONSTANT: u32 = 0;
const SC_INPUT: u32 = 1;
const SC_UNIFORM: u32 = 2;
const SC_OUTPUT: u32 = 3;
const SC_PUSH_CONSTANT: u32 = 9;
const SC_STORAGE_BUFFER: u32 = 12;

#[derive(Clone, Debug)]
enum Type {
    Scalar(u32),
    Vector(u32, u32),
    Matrix(u32, u32),
    Image {
        dim: u32,
        sampled: u32,
    },
    Sampler,
    SampledImage,
    Array(u32, u32),
    RuntimeArray(u32),
    Struct(Vec<u32>),
    /// Pointee type (the storage class is taken from the variable).
    Pointer(u32),
}

/// A type's shape for interface comparison (nesting bounded: SPIR-V from a user may be odd).
fn shape_of(id: u32, types: &HashMap<u32, Type>, constants: &HashMap<u32, u32>, depth: u32) -> String {
    if depth > 8 {
        return "?".into();
    }
    match types.get(&id) {
        Some(Type::Scalar(b)) => format!("<{b} bytes>"),
        Some(Type::Vector(c, n)) => format!("vec{n}{}", shape_of(*c, types, constants, depth + 1)),
        Some(Type::Matrix(c, n)) => format!("mat{n}x{}", shape_of(*c, types, constants, depth + 1)),
        Some(Type::Array(e, len)) => {
            format!("{}[{}]", shape_of(*e, types, constants, depth + 1), constants.get(len).copied().unwrap_or(0))
        }
        Some(Type::Struct(m)) => format!("struct of {}", m.len()),
        _ => "?".into(),
    }
}

fn string_at(words: &[u32]) -> String {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).take_while(|b| *b != 0).collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

pub fn reflect(spirv: &[u32]) -> Result<Reflection, String> {
    if spirv.len() < 5 || spirv[0] != 0x0723_0203 {
        return Err("not SPIR-V (bad magic number)".into());
    }
    let mut names: HashMap<u32, String> = HashMap::new();
    let mut member_names: HashMap<(u32, u32), String> = HashMap::new();
    let mut types: HashMap<u32, Type> = HashMap::new();
    let mut constants: HashMap<u32, u32> = HashMap::new();
    let mut decorations: HashMap<(u32, u32), u32> = HashMap::new();
    let mut flags: HashMap<u32, Vec<u32>> = HashMap::new();
    let mut member_offsets: HashMap<(u32, u32), u32> = HashMap::new();
    let mut matrix_strides: HashMap<(u32, u32), u32> = HashMap::new();
    let mut variables: Vec<(u32, u32, u32)> = Vec::new(); // (result id, pointer type, storage class)
    let mut stage = vk::ShaderStageFlags::empty();
    let mut local_size = None;

    let mut i = 5;
    while i < spirv.len() {
        let word = spirv[i];
        let (count, op) = ((word >> 16) as usize, word & 0xffff);
        if count == 0 || i + count > spirv.len() {
            return Err(format!("malformed instruction at word {i}"));
        }
        let a = &spirv[i + 1..i + count];
        match op {
            OP_NAME if !a.is_empty() => {
                names.insert(a[0], string_at(&a[1..]));
            }
            OP_MEMBER_NAME if a.len() >= 2 => {
                member_names.insert((a[0], a[1]), string_at(&a[2..]));
            }
            OP_ENTRY_POINT if !a.is_empty() => {
                stage = match a[0] {
                    0 => vk::ShaderStageFlags::VERTEX,
                    4 => vk::ShaderStageFlags::FRAGMENT,
                    5 => vk::ShaderStageFlags::COMPUTE,
                    _ => vk::ShaderStageFlags::ALL,
                };
            }
            OP_EXECUTION_MODE if a.len() >= 5 && a[1] == MODE_LOCAL_SIZE => local_size = Some([a[2], a[3], a[4]]),
            OP_TYPE_INT | OP_TYPE_FLOAT if a.len() >= 2 => {
                types.insert(a[0], Type::Scalar(a[1] / 8));
            }
            OP_TYPE_VECTOR if a.len() >= 3 => {
                types.insert(a[0], Type::Vector(a[1], a[2]));
            }
            OP_TYPE_MATRIX if a.len() >= 3 => {
                types.insert(a[0], Type::Matrix(a[1], a[2]));
            }
            OP_TYPE_IMAGE if a.len() >= 7 => {
                types.insert(a[0], Type::Image { dim: a[2], sampled: a[6] });
            }
            OP_TYPE_SAMPLER if !a.is_empty() => {
                types.insert(a[0], Type::Sampler);
            }
            OP_TYPE_SAMPLED_IMAGE if !a.is_empty() => {
                types.insert(a[0], Type::SampledImage);
            }
            OP_TYPE_ARRAY if a.len() >= 3 => {
                types.insert(a[0], Type::Array(a[1], a[2]));
            }
            OP_TYPE_RUNTIME_ARRAY if a.len() >= 2 => {
                types.insert(a[0], Type::RuntimeArray(a[1]));
            }
            OP_TYPE_STRUCT if !a.is_empty() => {
                types.insert(a[0], Type::Struct(a[1..].to_vec()));
            }
            OP_TYPE_POINTER if a.len() >= 3 => {
                types.insert(a[0], Type::Pointer(a[2]));
            }
            OP_CONSTANT if a.len() >= 3 => {
                constants.insert(a[1], a[2]);
            }
            OP_VARIABLE if a.len() >= 3 => variables.push((a[1], a[0], a[2])),
            OP_DECORATE if a.len() >= 2 => match a[1] {
                DEC_BINDING | DEC_DESCRIPTOR_SET | DEC_LOCATION | DEC_COMPONENT if a.len() >= 3 => {
                    decorations.insert((a[0], a[1]), a[2]);
                }
                d => flags.entry(a[0]).or_default().push(d),
            },
            OP_MEMBER_DECORATE if a.len() >= 4 => match a[2] {
                DEC_OFFSET => {
                    member_offsets.insert((a[0], a[1]), a[3]);
                }
                DEC_MATRIX_STRIDE => {
                    matrix_strides.insert((a[0], a[1]), a[3]);
                }
                _ => {}
            },
            _ => {}
        }
        i += count;
    }

    let has_flag = |id: u32, f: u32| flags.get(&id).map(|v| v.contains(&f)).unwrap_or(false);
    // Size of a type as laid out in a block (enough for push-constant sizes).
    fn size_of(
        id: u32,
        types: &HashMap<u32, Type>,
        constants: &HashMap<u32, u32>,
        offsets: &HashMap<(u32, u32), u32>,
    ) -> u32 {
        match types.get(&id) {
            Some(Type::Scalar(b)) => *b,
            Some(Type::Vector(c, n)) => size_of(*c, types, constants, offsets) * n,
            Some(Type::Matrix(c, n)) => size_of(*c, types, constants, offsets).max(16) * n,
            Some(Type::Array(e, len)) => {
                size_of(*e, types, constants, offsets) * constants.get(len).copied().unwrap_or(1)
            }
            Some(Type::Struct(members)) => members
                .iter()
                .enumerate()
                .map(|(m, t)| {
                    offsets.get(&(id, m as u32)).copied().unwrap_or(0) + size_of(*t, types, constants, offsets)
                })
                .max()
                .unwrap_or(0),
            _ => 0,
        }
    }

    let mut out = Reflection { stage, local_size, ..Default::default() };
    for (id, ptr, storage) in variables {
        let Some(Type::Pointer(mut pointee)) = types.get(&ptr).cloned() else {
            continue;
        };
        let mut count = 1;
        match types.get(&pointee) {
            Some(Type::Array(elem, len)) => {
                count = constants.get(len).copied().unwrap_or(1);
                pointee = *elem;
            }
            Some(Type::RuntimeArray(elem)) => {
                count = 0;
                pointee = *elem;
            }
            _ => {}
        }
        let block_name = || names.get(&pointee).cloned().unwrap_or_default();
        if let Some(Type::Struct(members)) = types.get(&pointee) {
            let list = (0..members.len() as u32)
                .map(|m| {
                    (
                        member_names.get(&(pointee, m)).cloned().unwrap_or_default(),
                        member_offsets.get(&(pointee, m)).copied().unwrap_or(0),
                    )
                })
                .collect();
            out.blocks.insert(block_name(), list);
        }
        if storage == SC_INPUT || storage == SC_OUTPUT {
            if let Some(location) = decorations.get(&(id, DEC_LOCATION)) {
                let shape = shape_of(pointee, &types, &constants, 0);
                let mut array = if count > 1 { format!("[{count}]") } else { String::new() };
                // How the value is interpolated and where in the location it sits are part of
                // the interface the other stage was compiled against.
                if let Some(c) = decorations.get(&(id, DEC_COMPONENT)) {
                    array += &format!(" component {c}");
                }
                if has_flag(id, DEC_FLAT) {
                    array += " flat";
                }
                if has_flag(id, DEC_NO_PERSPECTIVE) {
                    array += " noperspective";
                }
                out.interface.push(InterfaceVariable {
                    output: storage == SC_OUTPUT,
                    location: *location,
                    shape: shape + &array,
                });
            }
            continue;
        }
        if storage == SC_PUSH_CONSTANT {
            out.push_constant_size = Some(size_of(pointee, &types, &constants, &member_offsets));
            continue;
        }
        let ty = match (storage, types.get(&pointee)) {
            (SC_UNIFORM_CONSTANT, Some(Type::SampledImage)) => vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            (SC_UNIFORM_CONSTANT, Some(Type::Sampler)) => vk::DescriptorType::SAMPLER,
            (SC_UNIFORM_CONSTANT, Some(Type::Image { dim: 5, sampled: 1 })) => vk::DescriptorType::UNIFORM_TEXEL_BUFFER,
            (SC_UNIFORM_CONSTANT, Some(Type::Image { dim: 5, .. })) => vk::DescriptorType::STORAGE_TEXEL_BUFFER,
            (SC_UNIFORM_CONSTANT, Some(Type::Image { sampled: 2, .. })) => vk::DescriptorType::STORAGE_IMAGE,
            (SC_UNIFORM_CONSTANT, Some(Type::Image { .. })) => vk::DescriptorType::SAMPLED_IMAGE,
            (SC_UNIFORM, _) if has_flag(pointee, DEC_BUFFER_BLOCK) => vk::DescriptorType::STORAGE_BUFFER,
            (SC_UNIFORM, _) if has_flag(pointee, DEC_BLOCK) => vk::DescriptorType::UNIFORM_BUFFER,
            (SC_STORAGE_BUFFER, _) => vk::DescriptorType::STORAGE_BUFFER,
            _ => continue, // inputs, outputs, workgroup memory...
        };
        let (Some(set), Some(binding)) =
            (decorations.get(&(id, DEC_DESCRIPTOR_SET)), decorations.get(&(id, DEC_BINDING)))
        else {
            return Err(format!(
                "resource '{}' has no set/binding decoration",
                names.get(&id).cloned().unwrap_or_default()
            ));
        };
        let name = names.get(&id).filter(|n| !n.is_empty()).cloned().unwrap_or_else(block_name);
        out.bindings.push(ReflectedBinding { set: *set, binding: *binding, ty, count, name });
    }
    out.bindings.sort_by_key(|b| (b.set, b.binding));
    out.interface.sort();
    Ok(out)
}
