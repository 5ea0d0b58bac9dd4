//! Reading accessors as floats whatever their component type: float, or signed and unsigned
//! 8-, 16- and 32-bit integers, normalized or not (glTF's conversion rules), interleaved or
//! packed, with sparse substitutions applied. The `gltf` crate's typed readers only take the
//! types the core spec allows per attribute; KHR_mesh_quantization allows more.

use gltf::accessor::{DataType, Dimensions};

fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

/// One component at `b` (little-endian) as f32, normalized as glTF says when asked.
fn component(b: &[u8], t: DataType, normalized: bool) -> f32 {
    match t {
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
        DataType::I8 if normalized => (b[0] as i8 as f32 / 127.0).max(-1.0),
        DataType::I8 => b[0] as i8 as f32,
        DataType::U8 if normalized => b[0] as f32 / 255.0,
        DataType::U8 => b[0] as f32,
        DataType::I16 => {
            let v = i16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U16 => {
            let v = u16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized {
                v / 65535.0
            } else {
                v
            }
        }
    }
}

fn index(b: &[u8], t: gltf::accessor::sparse::IndexType) -> usize {
    use gltf::accessor::sparse::IndexType;
    match t {
        IndexType::U8 => b[0] as usize,
        IndexType::U16 => u16::from_le_bytes([b[0], b[1]]) as usize,
        IndexType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize,
    }
}

fn view_bytes<'b>(view: &gltf::buffer::View<'_>, buffers: &'b [gltf::buffer::Data]) -> Result<&'b [u8], String> {
    let data = buffers.get(view.buffer().index()).ok_or("its buffer is missing")?;
    data.0.get(view.offset()..view.offset() + view.length()).ok_or_else(|| "its bufferView runs past its buffer".into())
}

/// Every element of `acc` as `N` floats; `N` must match the accessor's type.
pub fn read_f32<const N: usize>(
    acc: &gltf::Accessor<'_>,
    buffers: &[gltf::buffer::Data],
) -> Result<Vec<[f32; N]>, String> {
    let dims = acc.dimensions().multiplicity();
    if dims != N || matches!(acc.dimensions(), Dimensions::Mat2 | Dimensions::Mat3 | Dimensions::Mat4) {
        return Err(format!("is {:?}, expected {N} components", acc.dimensions()));
    }
    let t = acc.data_type();
    let size = component_size(t);
    let elem = size * N;
    let count = acc.count();
    let normalized = acc.normalized();
    let mut out = vec![[0.0f32; N]; count];
    if let Some(view) = acc.view() {
        let bytes = view_bytes(&view, buffers)?;
        let stride = view.stride().unwrap_or(elem);
        if stride < elem {
            return Err(format!("byteStride {stride} is shorter than an element ({elem} bytes)"));
        }
        let start = acc.offset();
        if count > 0 && start + stride * (count - 1) + elem > bytes.len() {
            return Err("runs past the end of its bufferView".into());
        }
        for (i, e) in out.iter_mut().enumerate() {
            let at = start + i * stride;
            for (k, c) in e.iter_mut().enumerate() {
                *c = component(&bytes[at + k * size..], t, normalized);
            }
        }
    }
    if let Some(sparse) = acc.sparse() {
        let n = sparse.count();
        let idx = sparse.indices();
        let idx_bytes = view_bytes(&idx.view(), buffers)?;
        let isize = match idx.index_type() {
            gltf::accessor::sparse::IndexType::U8 => 1,
            gltf::accessor::sparse::IndexType::U16 => 2,
            gltf::accessor::sparse::IndexType::U32 => 4,
        };
        let vals = sparse.values();
        let val_bytes = view_bytes(&vals.view(), buffers)?;
        if idx.offset() + n * isize > idx_bytes.len() || vals.offset() + n * elem > val_bytes.len() {
            return Err("sparse data runs past its bufferView".into());
        }
        for s in 0..n {
            let i = index(&idx_bytes[idx.offset() + s * isize..], idx.index_type());
            let e = out.get_mut(i).ok_or_else(|| format!("sparse index {i} is out of range ({count} elements)"))?;
            for (k, c) in e.iter_mut().enumerate() {
                *c = component(&val_bytes[vals.offset() + s * elem + k * size..], t, normalized);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_follow_the_normalization_rules() {
        assert_eq!(component(&[127], DataType::I8, true), 1.0);
        assert_eq!(component(&[0x80], DataType::I8, true), -1.0); // -128 clamps to -1
        assert_eq!(component(&[255], DataType::U8, true), 1.0);
        assert_eq!(component(&0x7fffi16.to_le_bytes(), DataType::I16, true), 1.0);
        assert_eq!(component(&0x8000u16.to_le_bytes(), DataType::I16, true), -1.0);
        assert_eq!(component(&65535u16.to_le_bytes(), DataType::U16, true), 1.0);
        assert_eq!(component(&300u16.to_le_bytes(), DataType::U16, false), 300.0);
        assert_eq!(component(&1.5f32.to_le_bytes(), DataType::F32, false), 1.5);
    }
}
