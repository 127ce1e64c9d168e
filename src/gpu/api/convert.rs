//! wgpu's descriptor values in WebGPU's spelling, and back: each pair is written once,
//! in a table, so the two directions cannot disagree (a leaf).

use super::ops;

/// `fn to(wgpu value) -> String` and `fn from(&str) -> Option<wgpu value>` over one
/// table of pairs; a wgpu value outside the table is spelled by its Debug name, which
/// no executor accepts, so it fails there with that name.
macro_rules! spelling {
    ($to:ident, $from:ident, $ty:ty { $($v:ident => $s:literal),* $(,)? }) => {
        pub fn $to(v: $ty) -> String {
            match v {
                $(<$ty>::$v => $s.to_string(),)*
                #[allow(unreachable_patterns)]
                other => format!("{other:?}"),
            }
        }

        pub fn $from(s: &str) -> Option<$ty> {
            match s {
                $($s => Some(<$ty>::$v),)*
                _ => None,
            }
        }
    };
}

spelling!(texture_format, texture_format_from, wgpu::TextureFormat {
    R32Float => "r32float",
    Rg32Float => "rg32float",
    Rgba32Float => "rgba32float",
    Rgba16Float => "rgba16float",
    R32Uint => "r32uint",
    Rgba32Uint => "rgba32uint",
    Rgba8Unorm => "rgba8unorm",
    Bgra8Unorm => "bgra8unorm",
});

spelling!(texture_dimension, texture_dimension_from, wgpu::TextureDimension {
    D1 => "1d",
    D2 => "2d",
    D3 => "3d",
});

spelling!(view_dimension, view_dimension_from, wgpu::TextureViewDimension {
    D1 => "1d",
    D2 => "2d",
    D2Array => "2d-array",
    Cube => "cube",
    D3 => "3d",
});

spelling!(blend_factor, blend_factor_from, wgpu::BlendFactor {
    Zero => "zero",
    One => "one",
    Src => "src",
    OneMinusSrc => "one-minus-src",
    SrcAlpha => "src-alpha",
    OneMinusSrcAlpha => "one-minus-src-alpha",
    Dst => "dst",
    OneMinusDst => "one-minus-dst",
    DstAlpha => "dst-alpha",
    OneMinusDstAlpha => "one-minus-dst-alpha",
});

spelling!(blend_operation, blend_operation_from, wgpu::BlendOperation {
    Add => "add",
    Subtract => "subtract",
    ReverseSubtract => "reverse-subtract",
    Min => "min",
    Max => "max",
});

spelling!(topology, topology_from, wgpu::PrimitiveTopology {
    PointList => "point-list",
    LineList => "line-list",
    LineStrip => "line-strip",
    TriangleList => "triangle-list",
    TriangleStrip => "triangle-strip",
});

spelling!(front_face, front_face_from, wgpu::FrontFace {
    Ccw => "ccw",
    Cw => "cw",
});

spelling!(index_format, index_format_from, wgpu::IndexFormat {
    Uint16 => "uint16",
    Uint32 => "uint32",
});

pub fn cull_mode(c: Option<wgpu::Face>) -> String {
    match c {
        None => "none",
        Some(wgpu::Face::Front) => "front",
        Some(wgpu::Face::Back) => "back",
    }
    .to_string()
}

pub fn cull_mode_from(s: &str) -> Option<Option<wgpu::Face>> {
    Some(match s {
        "none" => None,
        "front" => Some(wgpu::Face::Front),
        "back" => Some(wgpu::Face::Back),
        _ => return None,
    })
}

pub fn layout_entry(e: &wgpu::BindGroupLayoutEntry) -> ops::LayoutEntry {
    let (buffer, texture) = match e.ty {
        wgpu::BindingType::Buffer { ty, .. } => {
            let ty = match ty {
                wgpu::BufferBindingType::Storage { read_only: true } => "read-only-storage",
                wgpu::BufferBindingType::Storage { read_only: false } => "storage",
                wgpu::BufferBindingType::Uniform => "uniform",
            };
            (Some(ops::BufferLayout { ty: ty.into() }), None)
        }
        wgpu::BindingType::Texture {
            sample_type,
            view_dimension: dim,
            ..
        } => {
            let sample_type = match sample_type {
                wgpu::TextureSampleType::Float { filterable: false } => "unfilterable-float",
                wgpu::TextureSampleType::Float { filterable: true } => "float",
                wgpu::TextureSampleType::Uint => "uint",
                wgpu::TextureSampleType::Sint => "sint",
                wgpu::TextureSampleType::Depth => "depth",
            };
            let layout = ops::TextureLayout {
                sample_type: sample_type.into(),
                view_dimension: view_dimension(dim),
            };
            (None, Some(layout))
        }
        ref other => unreachable!("ptkit binds buffers and textures only, not {other:?}"),
    };
    ops::LayoutEntry {
        binding: e.binding,
        visibility: e.visibility.bits(),
        buffer,
        texture,
    }
}

/// A WebGPU layout entry as wgpu's; `Err` names what is not understood.
pub fn layout_entry_from(e: &ops::LayoutEntry) -> Result<wgpu::BindGroupLayoutEntry, String> {
    let ty = match (&e.buffer, &e.texture) {
        (Some(b), None) => wgpu::BindingType::Buffer {
            ty: match b.ty.as_str() {
                "read-only-storage" => wgpu::BufferBindingType::Storage { read_only: true },
                "storage" => wgpu::BufferBindingType::Storage { read_only: false },
                "uniform" => wgpu::BufferBindingType::Uniform,
                t => return Err(format!("buffer binding type {t:?}")),
            },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        (None, Some(t)) => wgpu::BindingType::Texture {
            sample_type: match t.sample_type.as_str() {
                "unfilterable-float" => wgpu::TextureSampleType::Float { filterable: false },
                "float" => wgpu::TextureSampleType::Float { filterable: true },
                "uint" => wgpu::TextureSampleType::Uint,
                "sint" => wgpu::TextureSampleType::Sint,
                "depth" => wgpu::TextureSampleType::Depth,
                s => return Err(format!("texture sample type {s:?}")),
            },
            view_dimension: view_dimension_from(&t.view_dimension)
                .ok_or_else(|| format!("view dimension {:?}", t.view_dimension))?,
            multisampled: false,
        },
        _ => return Err(format!("binding {}: neither buffer nor texture", e.binding)),
    };
    Ok(wgpu::BindGroupLayoutEntry {
        binding: e.binding,
        visibility: wgpu::ShaderStages::from_bits(e.visibility)
            .ok_or_else(|| format!("visibility bits {:#x}", e.visibility))?,
        ty,
        count: None,
    })
}

pub fn primitive(p: &wgpu::PrimitiveState) -> ops::Primitive {
    ops::Primitive {
        topology: topology(p.topology),
        front_face: front_face(p.front_face),
        cull_mode: cull_mode(p.cull_mode),
    }
}

pub fn primitive_from(p: &ops::Primitive) -> Result<wgpu::PrimitiveState, String> {
    Ok(wgpu::PrimitiveState {
        topology: topology_from(&p.topology).ok_or_else(|| format!("topology {:?}", p.topology))?,
        front_face: front_face_from(&p.front_face)
            .ok_or_else(|| format!("front face {:?}", p.front_face))?,
        cull_mode: cull_mode_from(&p.cull_mode)
            .ok_or_else(|| format!("cull mode {:?}", p.cull_mode))?,
        ..Default::default()
    })
}

fn component(c: &wgpu::BlendComponent) -> ops::BlendComponent {
    ops::BlendComponent {
        src_factor: blend_factor(c.src_factor),
        dst_factor: blend_factor(c.dst_factor),
        operation: blend_operation(c.operation),
    }
}

fn component_from(c: &ops::BlendComponent) -> Result<wgpu::BlendComponent, String> {
    let factor = |s: &str| blend_factor_from(s).ok_or_else(|| format!("blend factor {s:?}"));
    Ok(wgpu::BlendComponent {
        src_factor: factor(&c.src_factor)?,
        dst_factor: factor(&c.dst_factor)?,
        operation: blend_operation_from(&c.operation)
            .ok_or_else(|| format!("blend operation {:?}", c.operation))?,
    })
}

pub fn color_target(t: &wgpu::ColorTargetState) -> ops::ColorTarget {
    ops::ColorTarget {
        format: texture_format(t.format),
        blend: t.blend.map(|b| ops::Blend {
            color: component(&b.color),
            alpha: component(&b.alpha),
        }),
        write_mask: t.write_mask.bits(),
    }
}

pub fn color_target_from(t: &ops::ColorTarget) -> Result<wgpu::ColorTargetState, String> {
    Ok(wgpu::ColorTargetState {
        format: texture_format_from(&t.format).ok_or_else(|| format!("format {:?}", t.format))?,
        blend: match &t.blend {
            Some(b) => Some(wgpu::BlendState {
                color: component_from(&b.color)?,
                alpha: component_from(&b.alpha)?,
            }),
            None => None,
        },
        write_mask: wgpu::ColorWrites::from_bits(t.write_mask)
            .ok_or_else(|| format!("write mask {:#x}", t.write_mask))?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every spelling reads back as the value it spells.
    #[test]
    fn spellings_round_trip() {
        for f in [
            wgpu::TextureFormat::R32Float,
            wgpu::TextureFormat::Rgba32Float,
            wgpu::TextureFormat::Rgba16Float,
        ] {
            assert_eq!(texture_format_from(&texture_format(f)), Some(f));
        }
        for b in [wgpu::BlendFactor::One, wgpu::BlendFactor::OneMinusSrcAlpha] {
            assert_eq!(blend_factor_from(&blend_factor(b)), Some(b));
        }
        let e = wgpu::BindGroupLayoutEntry {
            binding: 4,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D3,
                multisampled: false,
            },
            count: None,
        };
        assert_eq!(layout_entry_from(&layout_entry(&e)).unwrap(), e);
        let p = wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Cw,
            cull_mode: Some(wgpu::Face::Back),
            ..Default::default()
        };
        assert_eq!(primitive_from(&primitive(&p)).unwrap(), p);
        assert_eq!(texture_format_from("astc"), None);
    }
}
