//! A node kind's parameter uniform as a typed struct whose layout the tests can see:
//! [`uniform_struct!`](crate::uniform_struct) defines the `#[repr(C)]` struct (named
//! fields, `bytemuck::Pod`) and its [`Uniform::FIELDS`] (each field's name, byte offset
//! and size), and [`NodeKind::uniform`](super::NodeKind::uniform) returns
//! [`UniformBytes`], the bytes together with that layout. `tests/fusion.rs` checks the
//! layout against the WGSL `Params` naga reads from the kind's shader, field by field.
//!
//! A declarative macro, not a derive: encase (which would lay a struct out by WGSL's
//! rules) is not a dependency, and a derive of our own would need a proc-macro crate for
//! what `core::mem::offset_of!` already answers. The Rust struct keeps `#[repr(C)]`
//! layout, so a field lies where WGSL's uniform rules put the member of the same name
//! only when the struct is written for it: a `vec3<f32>` is `[f32; 3]` followed by a
//! 4-byte field (or `_pad…`), every `vec4`/`vec3` at a multiple of 16, the whole a
//! multiple of 16 (the macro refuses anything else at compile time). Fields named
//! `_pad…` are padding, written 0, and need no counterpart in the WGSL. (No WGSL name
//! may end in a digit: naga_oil refuses a module identifier naga's writers would rename,
//! hence `_pad_a`, `_pad_b`.)

/// One field of a uniform struct: its name, byte offset and size ([`Uniform::FIELDS`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UniformField {
    /// The field's name, the WGSL member's.
    pub name: &'static str,
    /// Its byte offset in the struct.
    pub offset: usize,
    /// Its size in bytes.
    pub size: usize,
}

impl UniformField {
    /// Whether the field is padding (`_pad…`), with no WGSL member to match.
    pub fn is_padding(&self) -> bool {
        self.name.starts_with("_pad")
    }
}

/// A uniform struct with its layout, implemented by [`uniform_struct!`](crate::uniform_struct).
pub trait Uniform: bytemuck::Pod {
    /// Every field, in declaration order.
    const FIELDS: &'static [UniformField];
}

/// A kind's uniform for some parameter values ([`NodeKind::uniform`](super::NodeKind::uniform)):
/// the bytes the runtime writes to the `params` buffer (it reads them as `[u8]`), and
/// the fields of the struct they were made from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UniformBytes {
    bytes: Vec<u8>,
    fields: &'static [UniformField],
}

impl UniformBytes {
    /// The bytes of `value`, with its type's layout.
    pub fn of<T: Uniform>(value: &T) -> UniformBytes {
        UniformBytes {
            bytes: bytemuck::bytes_of(value).to_vec(),
            fields: T::FIELDS,
        }
    }

    /// No uniform: a kind whose shader binds no `params` (its values come from the frame
    /// uniforms).
    pub fn none() -> UniformBytes {
        UniformBytes {
            bytes: Vec::new(),
            fields: &[],
        }
    }

    /// The fields of the struct the bytes were made from.
    pub fn fields(&self) -> &'static [UniformField] {
        self.fields
    }

    /// The bytes, owned.
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }
}

impl std::ops::Deref for UniformBytes {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        &self.bytes
    }
}

/// Defines a uniform struct: `#[repr(C)]`, `Clone`, `Copy`, `bytemuck::Pod` and
/// `Zeroable` (the caller's crate depends on `bytemuck`), and its
/// [`Uniform`](crate::runtime::Uniform) layout from `offset_of!` and `size_of`; its size
/// must be a multiple of 16 bytes (a compile-time check). Each field's name is the WGSL
/// `Params` member's (`_pad…` for padding). See the module doc of `runtime::uniform`.
///
/// ```
/// inkgraph::uniform_struct! {
///     /// Mirrors `Params` in `shaders/pointwise/ink.wgsl`.
///     struct Params {
///         line_color: [f32; 3],
///         opacity: f32,
///     }
/// }
/// use inkgraph::runtime::Uniform;
/// assert_eq!(Params::FIELDS[1].offset, 12);
/// ```
#[macro_export]
macro_rules! uniform_struct {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $($(#[$field_meta:meta])* $field_vis:vis $field:ident: $ty:ty),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
        $vis struct $name {
            $($(#[$field_meta])* $field_vis $field: $ty,)*
        }

        impl $crate::runtime::Uniform for $name {
            const FIELDS: &'static [$crate::runtime::UniformField] = &[$(
                $crate::runtime::UniformField {
                    name: stringify!($field),
                    offset: ::core::mem::offset_of!($name, $field),
                    size: ::core::mem::size_of::<$ty>(),
                },
            )*];
        }

        const _: () = assert!(
            ::core::mem::size_of::<$name>() % 16 == 0,
            "a uniform struct is a multiple of 16 bytes",
        );
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::uniform_struct! {
        struct Example {
            color: [f32; 3],
            opacity: f32,
            scale: f32,
            _pad: [f32; 3],
        }
    }

    #[test]
    fn the_fields_are_where_repr_c_puts_them() {
        let names: Vec<_> = Example::FIELDS
            .iter()
            .map(|f| (f.name, f.offset, f.size))
            .collect();
        assert_eq!(
            names,
            [
                ("color", 0, 12),
                ("opacity", 12, 4),
                ("scale", 16, 4),
                ("_pad", 20, 12)
            ]
        );
        assert!(Example::FIELDS[3].is_padding());
        let uniform = UniformBytes::of(&Example {
            color: [1.0, 2.0, 3.0],
            opacity: 4.0,
            scale: 5.0,
            _pad: [0.0; 3],
        });
        assert_eq!(uniform.len(), 32);
        assert_eq!(&uniform[12..16], 4.0f32.to_ne_bytes());
        assert_eq!(uniform.fields().len(), 4);
    }
}
