//! The versioned byte format of saved FMU states (little endian values, never raw memory).
//!
//! Layout, format version 2:
//!
//! | bytes | content |
//! | --- | --- |
//! | 8 | magic `PRRRFMUS` |
//! | 2 | format version (u16) |
//! | 4 | total length of the state in bytes, checksum included (u32) |
//! | 2 + n | length-prefixed interface token (the FMI 3 instantiation token of the model) |
//! | 1 | instance mode (see `instance::Mode`) |
//! | 8 + 1 + 8 | start time, stop-time-defined flag, stop time |
//! | … | every variable value (`Values::write`) |
//! | 4 + n | length-prefixed model state (`Model::save_state`: a version byte, then the fields its [`persistent!`](crate::persistent!) declaration lists, see [`Persist`]) |
//! | 4 | CRC-32 (IEEE) of every byte before it |
//!
//! [`frame`] and [`unframe`] add and check the length and the checksum: a truncated, extended or
//! corrupted state (every single-bit flip, every burst of up to 32 bits) is refused before a
//! single field is interpreted. The token makes a state restore only into an instance of the
//! same model and variable table — in another instance, another process, and either FMI
//! version of the model (both FMUs of a model share the binary and the table, so a state saved
//! through FMI 2 restores through FMI 3 and back). The explicit encoding makes the restore
//! bit-exact.
//!
//! Version 1 (no length, no checksum) is no longer read: its states cannot be told apart from
//! corrupted ones.

/// First bytes of every serialized state.
pub const MAGIC: &[u8; 8] = b"PRRRFMUS";
/// Version of the layout above; bump it when the layout changes.
pub const FORMAT_VERSION: u16 = 2;
/// Magic, version and length: the part of the header [`unframe`] reads before the checksum.
const HEADER_LEN: usize = MAGIC.len() + 2 + 4;
/// The trailing CRC-32.
const CHECKSUM_LEN: usize = 4;

/// A writer positioned after the header (magic, version, a length placeholder).
pub fn framed_writer() -> Writer {
    let mut w = Writer::default();
    w.bytes.extend_from_slice(MAGIC);
    w.u16(FORMAT_VERSION);
    w.u32(0);
    w
}

/// Completes what [`framed_writer`] began: fills in the length and appends the checksum.
pub fn frame(mut w: Writer) -> Vec<u8> {
    let total = (w.bytes.len() + CHECKSUM_LEN) as u32;
    w.bytes[MAGIC.len() + 2..HEADER_LEN].copy_from_slice(&total.to_le_bytes());
    let crc = crc32fast::hash(&w.bytes);
    w.u32(crc);
    w.bytes
}

/// Checks magic, version, length and checksum of a framed state; returns the bytes between
/// the header and the checksum.
pub fn unframe(bytes: &[u8]) -> Result<&[u8], StateError> {
    let len = bytes.len();
    if len < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(StateError::BadMagic { len });
    }
    if len < HEADER_LEN + CHECKSUM_LEN {
        return Err(StateError::TooShort {
            len,
            min: HEADER_LEN + CHECKSUM_LEN,
        });
    }
    let found = u16::from_le_bytes([bytes[8], bytes[9]]);
    if found != FORMAT_VERSION {
        return Err(StateError::FormatVersion { found });
    }
    let declared = u32::from_le_bytes(bytes[10..14].try_into().expect("4 bytes")) as usize;
    if declared != len {
        return Err(StateError::Length { len, declared });
    }
    let (body, crc) = bytes.split_at(len - CHECKSUM_LEN);
    let stored = u32::from_le_bytes(crc.try_into().expect("4 bytes"));
    let computed = crc32fast::hash(body);
    if stored != computed {
        return Err(StateError::Checksum { stored, computed });
    }
    Ok(&body[HEADER_LEN..])
}

/// Why a serialized state is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StateError {
    #[error("not a prrr FMU state (bad magic; {len} bytes)")]
    BadMagic { len: usize },
    #[error("serialized state is truncated: {len} bytes, every state has at least {min}")]
    TooShort { len: usize, min: usize },
    #[error("FMU state format version {found}, this FMU reads version {FORMAT_VERSION} only")]
    FormatVersion { found: u16 },
    #[error(
        "serialized state is {len} bytes long but its header says {declared}: it is \
         truncated, extended or corrupted"
    )]
    Length { len: usize, declared: usize },
    #[error(
        "serialized state is corrupted: its CRC-32 is {stored:08x}, its bytes give {computed:08x}"
    )]
    Checksum { stored: u32, computed: u32 },
    #[error("serialized state is truncated")]
    Truncated,
    #[error("{0} trailing bytes in serialized state")]
    Trailing(usize),
    #[error("invalid Boolean byte {0}")]
    InvalidBool(u8),
    #[error("state holds {found} value slots, this model has {expected}")]
    ValueSlots { found: usize, expected: usize },
    #[error("{model} state version {found}, expected {expected}")]
    ModelVersion {
        model: &'static str,
        found: u8,
        expected: u8,
    },
    /// A model's own check of what it restored.
    #[error("{0}")]
    Invalid(String),
}

/// The layer's instance code reports states as text.
impl From<StateError> for String {
    fn from(e: StateError) -> String {
        e.to_string()
    }
}

/// Appends little-endian values to a byte buffer.
#[derive(Debug, Default)]
pub struct Writer {
    pub bytes: Vec<u8>,
}

impl Writer {
    pub fn u8(&mut self, x: u8) {
        self.bytes.push(x);
    }
    pub fn u16(&mut self, x: u16) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn u32(&mut self, x: u32) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn u64(&mut self, x: u64) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn i32(&mut self, x: i32) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
    pub fn bool(&mut self, x: bool) {
        self.u8(u8::from(x));
    }
    /// Length-prefixed (u32) bytes.
    pub fn bytes(&mut self, b: &[u8]) {
        self.u32(b.len() as u32);
        self.bytes.extend_from_slice(b);
    }
}

/// Reads what a [`Writer`] wrote; every read checks the remaining length.
#[derive(Debug)]
pub struct Reader<'a> {
    rest: &'a [u8],
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Reader { rest: bytes }
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], StateError> {
        if self.rest.len() < N {
            return Err(StateError::Truncated);
        }
        let (head, tail) = self.rest.split_at(N);
        self.rest = tail;
        Ok(head.try_into().expect("split_at gave N bytes"))
    }

    pub fn u8(&mut self) -> Result<u8, StateError> {
        Ok(self.take::<1>()?[0])
    }
    pub fn u16(&mut self) -> Result<u16, StateError> {
        Ok(u16::from_le_bytes(self.take()?))
    }
    pub fn u32(&mut self) -> Result<u32, StateError> {
        Ok(u32::from_le_bytes(self.take()?))
    }
    pub fn u64(&mut self) -> Result<u64, StateError> {
        Ok(u64::from_le_bytes(self.take()?))
    }
    pub fn i32(&mut self) -> Result<i32, StateError> {
        Ok(i32::from_le_bytes(self.take()?))
    }
    pub fn f64(&mut self) -> Result<f64, StateError> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn bool(&mut self) -> Result<bool, StateError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(StateError::InvalidBool(b)),
        }
    }
    /// Length-prefixed (u32) bytes.
    pub fn bytes(&mut self) -> Result<&'a [u8], StateError> {
        let n = self.u32()? as usize;
        if self.rest.len() < n {
            return Err(StateError::Truncated);
        }
        let (head, tail) = self.rest.split_at(n);
        self.rest = tail;
        Ok(head)
    }
    /// Fails unless every byte was consumed.
    pub fn finish(self) -> Result<(), StateError> {
        if self.rest.is_empty() {
            Ok(())
        } else {
            Err(StateError::Trailing(self.rest.len()))
        }
    }
}

/// A value a model keeps in its FMU state, written and read field by field in little endian,
/// never as raw memory: primitives, arrays, `Option` (a flag, then the value), `Vec` (a u32
/// length, then the items) and tuples. A model's own structs get it from [`persistent!`]
/// (crate::persistent!), which lists their saved fields once for both directions.
pub trait Persist: Sized {
    fn save(&self, w: &mut Writer);
    fn load(r: &mut Reader<'_>) -> Result<Self, StateError>;
}

macro_rules! primitive {
    ($($t:ty),*) => {$(
        impl Persist for $t {
            fn save(&self, w: &mut Writer) {
                w.bytes.extend_from_slice(&self.to_le_bytes());
            }
            fn load(r: &mut Reader<'_>) -> Result<Self, StateError> {
                Ok(<$t>::from_le_bytes(r.take()?))
            }
        }
    )*};
}
primitive!(u8, u16, u32, u64, i32, f64);

impl Persist for bool {
    fn save(&self, w: &mut Writer) {
        w.bool(*self);
    }
    fn load(r: &mut Reader<'_>) -> Result<Self, StateError> {
        r.bool()
    }
}

impl<T: Persist, const N: usize> Persist for [T; N] {
    fn save(&self, w: &mut Writer) {
        self.iter().for_each(|x| x.save(w));
    }
    fn load(r: &mut Reader<'_>) -> Result<Self, StateError> {
        let items = (0..N).map(|_| T::load(r)).collect::<Result<Vec<T>, _>>()?;
        Ok(items
            .try_into()
            .unwrap_or_else(|_| unreachable!("N items were read")))
    }
}

impl<T: Persist> Persist for Option<T> {
    fn save(&self, w: &mut Writer) {
        w.bool(self.is_some());
        if let Some(x) = self {
            x.save(w);
        }
    }
    fn load(r: &mut Reader<'_>) -> Result<Self, StateError> {
        if r.bool()? {
            T::load(r).map(Some)
        } else {
            Ok(None)
        }
    }
}

impl<T: Persist> Persist for Vec<T> {
    fn save(&self, w: &mut Writer) {
        w.u32(self.len() as u32);
        self.iter().for_each(|x| x.save(w));
    }
    /// Reads item by item without reserving the stated length first, so a state cannot make the
    /// reader allocate more than its own size.
    fn load(r: &mut Reader<'_>) -> Result<Self, StateError> {
        let n = r.u32()?;
        (0..n).map(|_| T::load(r)).collect()
    }
}

impl<A: Persist, B: Persist> Persist for (A, B) {
    fn save(&self, w: &mut Writer) {
        self.0.save(w);
        self.1.save(w);
    }
    fn load(r: &mut Reader<'_>) -> Result<Self, StateError> {
        Ok((A::load(r)?, B::load(r)?))
    }
}

/// A model's state as its `Model::save_state` writes it: a version byte of the model's own,
/// then `state`.
pub fn save_versioned<T: Persist>(version: u8, state: &T, w: &mut Writer) {
    w.u8(version);
    state.save(w);
}

/// Reads what [`save_versioned`] wrote, refusing another `version` of `model`'s state.
pub fn load_versioned<T: Persist>(
    model: &'static str,
    version: u8,
    r: &mut Reader<'_>,
) -> Result<T, StateError> {
    let found = r.u8()?;
    if found != version {
        return Err(StateError::ModelVersion {
            model,
            found,
            expected: version,
        });
    }
    T::load(r)
}

/// Implements [`Persist`] for a struct by listing its saved fields once, in the order of the
/// bytes: `persistent!(Name { a, b, c })` saves and loads every field (the compiler checks none
/// is missing); `persistent!(Name { a, b, .. })` saves `a` and `b` and loads the others from
/// `Default` (caches and values the model recomputes). `field with codec` saves a field of a
/// foreign type through the functions `codec::save(&T, &mut Writer)` and
/// `codec::load(&mut Reader) -> Result<T, StateError>` of a module in scope.
///
/// ```
/// use prrr_fmi_export::state::{Persist, Reader, Writer};
/// #[derive(Debug, Default, PartialEq)]
/// struct Axis {
///     position: f64,
///     count: Option<i32>,
///     cache: Vec<f64>,
/// }
/// prrr_fmi_export::persistent!(Axis { position, count, .. });
/// let axis = Axis { position: 1.5, count: Some(3), cache: vec![2.0] };
/// let mut w = Writer::default();
/// axis.save(&mut w);
/// assert_eq!(w.bytes.len(), 8 + 1 + 4);
/// let back = Axis::load(&mut Reader::new(&w.bytes)).unwrap();
/// assert_eq!(back, Axis { cache: Vec::new(), ..axis });
/// ```
#[macro_export]
macro_rules! persistent {
    ($ty:ident { $($field:ident $(with $codec:ident)?),+ $(,)? }) => {
        $crate::__persistent_impl!($ty [$($field $(with $codec)?),+] []);
    };
    ($ty:ident { $($field:ident $(with $codec:ident)?,)+ .. }) => {
        $crate::__persistent_impl!(
            $ty [$($field $(with $codec)?),+] [..::core::default::Default::default()]
        );
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __persistent_impl {
    ($ty:ident [$($field:ident $(with $codec:ident)?),+] [$($rest:tt)*]) => {
        impl $crate::state::Persist for $ty {
            fn save(&self, w: &mut $crate::state::Writer) {
                $( $crate::__persistent_save!(self.$field, w $(, $codec)?); )+
            }
            fn load(
                r: &mut $crate::state::Reader<'_>,
            ) -> ::core::result::Result<Self, $crate::state::StateError> {
                ::core::result::Result::Ok($ty {
                    $( $field: $crate::__persistent_load!(r $(, $codec)?), )+
                    $($rest)*
                })
            }
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __persistent_save {
    ($x:expr, $w:ident) => {
        $crate::state::Persist::save(&$x, $w)
    };
    ($x:expr, $w:ident, $codec:ident) => {
        $codec::save(&$x, $w)
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __persistent_load {
    ($r:ident) => {
        $crate::state::Persist::load($r)?
    };
    ($r:ident, $codec:ident) => {
        $codec::load($r)?
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<u8> {
        let mut w = framed_writer();
        w.bytes(b"token");
        w.f64(1.5);
        w.bool(true);
        frame(w)
    }

    #[test]
    fn a_framed_state_unframes_to_its_body() {
        let bytes = sample();
        let body = unframe(&bytes).unwrap();
        let mut r = Reader::new(body);
        assert_eq!(r.bytes().unwrap(), b"token");
        assert_eq!(r.f64().unwrap(), 1.5);
        assert!(r.bool().unwrap());
        r.finish().unwrap();
    }

    #[test]
    fn every_bit_flip_and_every_truncation_is_refused() {
        let bytes = sample();
        for bit in 0..bytes.len() * 8 {
            let mut b = bytes.clone();
            b[bit / 8] ^= 1 << (bit % 8);
            assert!(unframe(&b).is_err(), "flip of bit {bit} accepted");
        }
        for n in 0..bytes.len() {
            assert!(unframe(&bytes[..n]).is_err(), "truncation to {n} accepted");
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(unframe(&longer).is_err());
    }

    #[test]
    fn persistent_values_round_trip_and_refuse_what_they_did_not_write() {
        let value: (Vec<[f64; 2]>, Option<(i32, bool)>) =
            (vec![[1.5, -0.0], [f64::MAX, 3.0]], Some((-7, true)));
        let mut w = Writer::default();
        save_versioned(4, &value, &mut w);
        // version, length, 4 f64, flag, i32, bool.
        assert_eq!(w.bytes.len(), 1 + 4 + 4 * 8 + 1 + 4 + 1);
        let mut r = Reader::new(&w.bytes);
        let back: (Vec<[f64; 2]>, Option<(i32, bool)>) = load_versioned("m", 4, &mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(back.0[0][1].to_bits(), (-0.0f64).to_bits());
        assert_eq!(back, value);
        assert_eq!(
            load_versioned::<u8>("m", 5, &mut Reader::new(&w.bytes)),
            Err(StateError::ModelVersion {
                model: "m",
                found: 4,
                expected: 5
            })
        );
        for n in 0..w.bytes.len() {
            let mut r = Reader::new(&w.bytes[..n]);
            let cut = load_versioned::<(Vec<[f64; 2]>, Option<(i32, bool)>)>("m", 4, &mut r);
            assert_eq!(cut, Err(StateError::Truncated), "cut to {n} bytes");
        }
        let mut bad = w.bytes.clone();
        *bad.last_mut().unwrap() = 2;
        assert_eq!(
            load_versioned::<(Vec<[f64; 2]>, Option<(i32, bool)>)>("m", 4, &mut Reader::new(&bad)),
            Err(StateError::InvalidBool(2))
        );
    }
}
