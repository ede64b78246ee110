//! The machinery behind the one `dialect!` table in `msg.rs`: field codecs, the field list each
//! message declares (as MAVLink's XML defines it) and CRC_EXTRA computed from that list at
//! compile time, exactly as pymavlink's `mavparse.message_checksum` does.

use super::crc::Crc16;

/// A message type of the dialect: id, name, declared fields and its little-endian wire form.
pub trait Message: Sized {
    const ID: u32;
    /// The XML name (`"HEARTBEAT"`), part of the CRC_EXTRA seed.
    const NAME: &'static str;
    /// Base fields in wire order (what CRC_EXTRA covers).
    const FIELDS: &'static [&'static [Field]];
    /// Extension fields in declaration order (not covered by CRC_EXTRA).
    const EXTENSIONS: &'static [&'static [Field]];
    const CRC_EXTRA: u8;
    /// Full payload length (base and declared extension fields).
    const LEN: usize;
    /// Writes the full `LEN`-byte payload.
    fn encode(&self, payload: &mut [u8]);
    /// Reads a payload already zero-extended to `LEN` (MAVLink 2 truncates trailing zeros).
    fn decode(payload: &[u8]) -> Self;
}

/// MAVLink's field types, named as in the XML.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    F32,
    Char,
}

impl Ty {
    pub const fn size(self) -> usize {
        match self {
            Ty::U8 | Ty::I8 | Ty::Char => 1,
            Ty::U16 | Ty::I16 => 2,
            Ty::U32 | Ty::I32 | Ty::F32 => 4,
            Ty::U64 => 8,
        }
    }

    /// The type as the XML spells it (the CRC_EXTRA seed uses this spelling).
    pub const fn xml(self) -> &'static str {
        match self {
            Ty::U8 => "uint8_t",
            Ty::I8 => "int8_t",
            Ty::U16 => "uint16_t",
            Ty::I16 => "int16_t",
            Ty::U32 => "uint32_t",
            Ty::I32 => "int32_t",
            Ty::U64 => "uint64_t",
            Ty::F32 => "float",
            Ty::Char => "char",
        }
    }
}

/// One field of the XML: name, type and array length (0 for a scalar).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    pub name: &'static str,
    pub ty: Ty,
    pub array_len: u8,
}

impl Field {
    pub const fn new(name: &'static str, ty: Ty, array_len: u8) -> Self {
        Field {
            name,
            ty,
            array_len,
        }
    }

    pub const fn size(&self) -> usize {
        let n = if self.array_len == 0 {
            1
        } else {
            self.array_len as usize
        };
        n * self.ty.size()
    }
}

const fn crc_str(mut c: Crc16, s: &str) -> Crc16 {
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() {
        c = c.with(b[i]);
        i += 1;
    }
    c.with(b' ')
}

/// CRC_EXTRA: CRC-16/MCRF4XX over "NAME " then "type name " (and the array length byte) of
/// each base field in wire order, folded to 8 bits.
pub const fn crc_extra_of(name: &str, fields: &[&[Field]]) -> u8 {
    let mut c = crc_str(Crc16::new(), name);
    let mut i = 0;
    while i < fields.len() {
        let mut j = 0;
        while j < fields[i].len() {
            let f = &fields[i][j];
            c = crc_str(c, f.ty.xml());
            c = crc_str(c, f.name);
            if f.array_len != 0 {
                c = c.with(f.array_len);
            }
            j += 1;
        }
        i += 1;
    }
    let v = c.value();
    (v as u8) ^ ((v >> 8) as u8)
}

/// Payload bytes a field list occupies.
pub const fn len_of(fields: &[&[Field]]) -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < fields.len() {
        let mut j = 0;
        while j < fields[i].len() {
            n += fields[i][j].size();
            j += 1;
        }
        i += 1;
    }
    n
}

/// Whether base fields are in MAVLink wire order (largest element type first; the sort is stable).
pub const fn in_wire_order(fields: &[&[Field]]) -> bool {
    let mut prev = usize::MAX;
    let mut i = 0;
    while i < fields.len() {
        let mut j = 0;
        while j < fields[i].len() {
            let s = fields[i][j].ty.size();
            if s > prev {
                return false;
            }
            prev = s;
            j += 1;
        }
        i += 1;
    }
    true
}

/// Little-endian codec of one Rust field type.
pub trait Wire: Copy {
    const SIZE: usize;
    const ZERO: Self;
    fn put(self, b: &mut [u8], off: usize);
    fn get(b: &[u8], off: usize) -> Self;
}

/// The XML type a scalar Rust field type is declared as (`char` fields are `u8` in Rust and
/// named apart by `__mav_ty!`).
pub trait XmlTy {
    const TY: Ty;
}

macro_rules! wire_scalar {
    ($($t:ty = $ty:ident),*) => {$(
        impl XmlTy for $t {
            const TY: Ty = Ty::$ty;
        }

        impl Wire for $t {
            const SIZE: usize = core::mem::size_of::<$t>();
            const ZERO: Self = 0 as $t;
            fn put(self, b: &mut [u8], off: usize) {
                b[off..off + Self::SIZE].copy_from_slice(&self.to_le_bytes());
            }
            fn get(b: &[u8], off: usize) -> Self {
                let mut a = [0u8; core::mem::size_of::<$t>()];
                a.copy_from_slice(&b[off..off + Self::SIZE]);
                <$t>::from_le_bytes(a)
            }
        }
    )*};
}
wire_scalar!(
    u8 = U8,
    i8 = I8,
    u16 = U16,
    i16 = I16,
    u32 = U32,
    i32 = I32,
    u64 = U64,
    f32 = F32
);

impl<T: Wire, const N: usize> Wire for [T; N] {
    const SIZE: usize = T::SIZE * N;
    const ZERO: Self = [T::ZERO; N];
    fn put(self, b: &mut [u8], off: usize) {
        for (i, v) in self.into_iter().enumerate() {
            v.put(b, off + i * T::SIZE);
        }
    }
    fn get(b: &[u8], off: usize) -> Self {
        core::array::from_fn(|i| T::get(b, off + i * T::SIZE))
    }
}

/// Called once per message of the dialect by `msg::visit_all` (host tests walk the table).
pub trait Visit {
    fn visit<M: Message + Default + core::fmt::Debug + PartialEq>(&mut self);
}

/// The Rust type of a declared field type (`char` is a byte).
#[doc(hidden)]
#[macro_export]
macro_rules! __mav_rust_ty {
    (char) => {
        u8
    };
    ([$t:tt; $n:literal]) => {
        [$crate::__mav_rust_ty!($t); $n]
    };
    ($t:ident) => {
        $t
    };
}

/// The XML type of a declared (element) type.
#[doc(hidden)]
#[macro_export]
macro_rules! __mav_ty {
    (char) => {
        $crate::mavlink::dialect::Ty::Char
    };
    ($t:ident) => {
        <$t as $crate::mavlink::dialect::XmlTy>::TY
    };
}

/// The XML fields one Rust field stands for: `[T; N] as [names]` is N scalar fields, `[T; N]`
/// a MAVLink array, a scalar one field; `as "name"` gives the XML name where Rust's differs.
#[doc(hidden)]
#[macro_export]
macro_rules! __mav_fields {
    ($f:ident, [$t:tt; $n:literal], [$($w:literal),* $(,)?]) => {
        &[$($crate::mavlink::dialect::Field::new($w, $crate::__mav_ty!($t), 0)),*]
    };
    ($f:ident, [$t:tt; $n:literal], $w:literal) => {
        &[$crate::mavlink::dialect::Field::new($w, $crate::__mav_ty!($t), $n)]
    };
    ($f:ident, [$t:tt; $n:literal]) => {
        &[$crate::mavlink::dialect::Field::new(stringify!($f), $crate::__mav_ty!($t), $n)]
    };
    ($f:ident, $t:tt, $w:literal) => {
        &[$crate::mavlink::dialect::Field::new($w, $crate::__mav_ty!($t), 0)]
    };
    ($f:ident, $t:tt) => {
        &[$crate::mavlink::dialect::Field::new(stringify!($f), $crate::__mav_ty!($t), 0)]
    };
}

/// Declares the dialect: per message its id, XML name and fields (base fields in wire order,
/// then, after `<extensions/>` as in the XML, the extensions in declaration order); generates the structs, their `Message` impls, `crc_extra(id)` and
/// `visit_all`. A declaration out of wire order, or whose field list does not cover the Rust
/// fields, fails to compile.
#[doc(hidden)]
#[macro_export]
macro_rules! __mav_dialect {
    ($(
        $(#[$doc:meta])*
        $name:ident = $id:literal, $xml:literal {
            $($f:ident : $t:tt $(as $w:tt)?),* $(,)?
            $(<extensions/> $($xf:ident : $xt:tt $(as $xw:tt)?),* $(,)?)?
        }
    )*) => {
        $(
            $(#[$doc])*
            #[derive(Clone, Copy, Debug, PartialEq)]
            pub struct $name {
                $(pub $f: $crate::__mav_rust_ty!($t),)*
                $($(pub $xf: $crate::__mav_rust_ty!($xt),)*)?
            }

            impl Default for $name {
                fn default() -> Self {
                    use $crate::mavlink::dialect::Wire;
                    $name {
                        $($f: <$crate::__mav_rust_ty!($t)>::ZERO,)*
                        $($($xf: <$crate::__mav_rust_ty!($xt)>::ZERO,)*)?
                    }
                }
            }

            impl $crate::mavlink::dialect::Message for $name {
                const ID: u32 = $id;
                const NAME: &'static str = $xml;
                const FIELDS: &'static [&'static [$crate::mavlink::dialect::Field]] =
                    &[$($crate::__mav_fields!($f, $t $(, $w)?)),*];
                const EXTENSIONS: &'static [&'static [$crate::mavlink::dialect::Field]] =
                    &[$($($crate::__mav_fields!($xf, $xt $(, $xw)?)),*)?];
                const CRC_EXTRA: u8 =
                    $crate::mavlink::dialect::crc_extra_of($xml, Self::FIELDS);
                const LEN: usize = 0
                    $(+ <$crate::__mav_rust_ty!($t) as $crate::mavlink::dialect::Wire>::SIZE)*
                    $($(+ <$crate::__mav_rust_ty!($xt) as $crate::mavlink::dialect::Wire>::SIZE)*)?;

                #[allow(unused_assignments)]
                fn encode(&self, b: &mut [u8]) {
                    use $crate::mavlink::dialect::Wire;
                    let mut o = 0;
                    $(self.$f.put(b, o); o += <$crate::__mav_rust_ty!($t)>::SIZE;)*
                    $($(self.$xf.put(b, o); o += <$crate::__mav_rust_ty!($xt)>::SIZE;)*)?
                }

                #[allow(unused_assignments)]
                fn decode(b: &[u8]) -> Self {
                    use $crate::mavlink::dialect::Wire;
                    let mut o = 0;
                    $(let $f = <$crate::__mav_rust_ty!($t)>::get(b, o);
                      o += <$crate::__mav_rust_ty!($t)>::SIZE;)*
                    $($(let $xf = <$crate::__mav_rust_ty!($xt)>::get(b, o);
                      o += <$crate::__mav_rust_ty!($xt)>::SIZE;)*)?
                    $name { $($f,)* $($($xf,)*)? }
                }
            }

            const _: () = {
                use $crate::mavlink::dialect::{in_wire_order, len_of, Message};
                assert!(in_wire_order(<$name>::FIELDS), concat!($xml, ": fields not in wire order"));
                assert!(
                    len_of(<$name>::FIELDS) + len_of(<$name>::EXTENSIONS) == <$name>::LEN,
                    concat!($xml, ": field list does not match the Rust fields")
                );
            };
        )*

        /// CRC_EXTRA of every message of the dialect (None: not ours, its CRC cannot be checked).
        pub fn crc_extra(msgid: u32) -> Option<u8> {
            use $crate::mavlink::dialect::Message;
            match msgid {
                $(<$name>::ID => Some(<$name>::CRC_EXTRA),)*
                _ => None,
            }
        }

        /// Calls `v.visit::<M>()` for every message of the dialect.
        pub fn visit_all<V: $crate::mavlink::dialect::Visit>(v: &mut V) {
            $(v.visit::<$name>();)*
        }
    };
}
