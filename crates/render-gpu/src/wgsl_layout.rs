//! GPU records declared once, in Rust, with their WGSL twins generated from the same field list.
//!
//! [`gpu_record!`](crate::gpu_record) declares a `#[repr(C)]`, `Pod` struct and implements
//! [`GpuRecord`] for it: the WGSL `struct` declaration with the same member names, in the same
//! order, is [`GpuRecord::wgsl_struct`]. The shader sources are assembled from these
//! declarations and the `.wgsl` files (`shaders`), so a member is never written by hand twice.
//! Fields whose name starts with `_pad` are explicit Rust padding and are left out of WGSL (the
//! WGSL struct's own size rounding covers them).
//!
//! What the generation cannot guarantee — that WGSL's alignment rules put every member at the
//! offset Rust gives it — is checked by a test that lays the generated structs out with naga and
//! compares member offsets and struct sizes with `offset_of!` and `size_of`. A second test checks
//! that every member is read by some shader, so a record holds no field that nothing reads.

/// A Rust field type and its WGSL spelling. Only types whose WGSL alignment Rust can match with
/// explicit padding are implemented: scalars, `vec2`/`vec3`/`vec4` of 32-bit scalars, `mat4x4`
/// and arrays of `mat4x4`.
pub trait WgslType {
    /// The WGSL type, e.g. `vec4<f32>`.
    fn wgsl() -> String;
}

macro_rules! wgsl_type {
    ($($rust:ty => $wgsl:literal),* $(,)?) => {
        $(impl WgslType for $rust {
            fn wgsl() -> String {
                $wgsl.to_string()
            }
        })*
    };
}

wgsl_type! {
    f32 => "f32",
    u32 => "u32",
    [f32; 2] => "vec2<f32>",
    [f32; 3] => "vec3<f32>",
    [f32; 4] => "vec4<f32>",
    [u32; 2] => "vec2<u32>",
    [u32; 3] => "vec3<u32>",
    [u32; 4] => "vec4<u32>",
    [[f32; 4]; 4] => "mat4x4<f32>",
    colorimetry::display::DisplayParamsGpu => "DisplayParams",
    colorimetry::display::FalseColorParamsGpu => "FalseColorParams",
}

impl<const N: usize> WgslType for [[[f32; 4]; 4]; N] {
    fn wgsl() -> String {
        format!("array<mat4x4<f32>, {N}>")
    }
}

/// One member of a record: its name, byte offset in the Rust struct and WGSL type.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecordField {
    pub name: &'static str,
    pub offset: usize,
    pub wgsl: String,
}

impl RecordField {
    /// Explicit Rust padding, absent from WGSL.
    pub fn is_padding(&self) -> bool {
        self.name.starts_with("_pad")
    }
}

/// A GPU record: a `Pod` struct with a WGSL twin ([`gpu_record!`](crate::gpu_record)).
pub trait GpuRecord: bytemuck::Pod {
    /// The WGSL struct name.
    const WGSL_NAME: &'static str;

    /// Every field in declaration order, padding included.
    fn fields() -> Vec<RecordField>;

    /// The WGSL `struct` declaration (padding fields left out).
    fn wgsl_struct() -> String {
        let mut s = format!("struct {} {{\n", Self::WGSL_NAME);
        for f in Self::fields().iter().filter(|f| !f.is_padding()) {
            s += &format!("    {}: {},\n", f.name, f.wgsl);
        }
        s + "}\n"
    }
}

/// Declares a GPU record (module doc): `gpu_record! { /// doc  pub struct LampGpu => "Lamp" {
/// /// doc  lamp_from_world: [[f32; 4]; 4], … } }`.
#[macro_export]
macro_rules! gpu_record {
    (
        $(#[$meta:meta])*
        pub struct $name:ident => $wgsl:literal {
            $( $(#[$fmeta:meta])* $field:ident : $ty:ty ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: $ty ),*
        }

        impl $crate::wgsl_layout::GpuRecord for $name {
            const WGSL_NAME: &'static str = $wgsl;

            fn fields() -> Vec<$crate::wgsl_layout::RecordField> {
                vec![$($crate::wgsl_layout::RecordField {
                    name: stringify!($field),
                    offset: std::mem::offset_of!($name, $field),
                    wgsl: <$ty as $crate::wgsl_layout::WgslType>::wgsl(),
                }),*]
            }
        }
    };
}

/// A WGSL `const` generated from a Rust constant, so the two cannot disagree.
#[derive(Clone, Debug, PartialEq)]
pub enum WgslConst {
    U32(&'static str, u32),
    F32(&'static str, f32),
}

impl WgslConst {
    /// The declaration, e.g. `const MAX_MOVING_VEHICLES: u32 = 64u;`.
    pub fn declaration(&self) -> String {
        match self {
            WgslConst::U32(name, v) => format!("const {name}: u32 = {v}u;\n"),
            WgslConst::F32(name, v) => format!("const {name}: f32 = {v:?};\n"),
        }
    }

    /// The constant's WGSL name.
    pub fn name(&self) -> &'static str {
        match self {
            WgslConst::U32(n, _) | WgslConst::F32(n, _) => n,
        }
    }
}
