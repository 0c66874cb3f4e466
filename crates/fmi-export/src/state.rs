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
//! | 4 + n | length-prefixed model state (`Model::save_state`, model-versioned) |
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
pub fn unframe(bytes: &[u8]) -> Result<&[u8], String> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(format!(
            "not a prrr FMU state (bad magic; {} bytes)",
            bytes.len()
        ));
    }
    if bytes.len() < HEADER_LEN + CHECKSUM_LEN {
        return Err(format!(
            "serialized state is truncated: {} bytes, every state has at least {}",
            bytes.len(),
            HEADER_LEN + CHECKSUM_LEN
        ));
    }
    let version = u16::from_le_bytes([bytes[8], bytes[9]]);
    if version != FORMAT_VERSION {
        return Err(format!(
            "FMU state format version {version}, this FMU reads version {FORMAT_VERSION} only"
        ));
    }
    let declared = u32::from_le_bytes(bytes[10..14].try_into().expect("4 bytes")) as usize;
    if declared != bytes.len() {
        return Err(format!(
            "serialized state is {} bytes long but its header says {declared}: it is \
             truncated, extended or corrupted",
            bytes.len()
        ));
    }
    let (body, crc) = bytes.split_at(bytes.len() - CHECKSUM_LEN);
    let stored = u32::from_le_bytes(crc.try_into().expect("4 bytes"));
    let computed = crc32fast::hash(body);
    if stored != computed {
        return Err(format!(
            "serialized state is corrupted: its CRC-32 is {stored:08x}, its bytes give \
             {computed:08x}"
        ));
    }
    Ok(&body[HEADER_LEN..])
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

    fn take<const N: usize>(&mut self) -> Result<[u8; N], String> {
        if self.rest.len() < N {
            return Err("serialized state is truncated".into());
        }
        let (head, tail) = self.rest.split_at(N);
        self.rest = tail;
        Ok(head.try_into().expect("split_at gave N bytes"))
    }

    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take::<1>()?[0])
    }
    pub fn u16(&mut self) -> Result<u16, String> {
        Ok(u16::from_le_bytes(self.take()?))
    }
    pub fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take()?))
    }
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take()?))
    }
    pub fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.take()?))
    }
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn bool(&mut self) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("invalid Boolean byte {b}")),
        }
    }
    /// Length-prefixed (u32) bytes.
    pub fn bytes(&mut self) -> Result<&'a [u8], String> {
        let n = self.u32()? as usize;
        if self.rest.len() < n {
            return Err("serialized state is truncated".into());
        }
        let (head, tail) = self.rest.split_at(n);
        self.rest = tail;
        Ok(head)
    }
    /// Fails unless every byte was consumed.
    pub fn finish(self) -> Result<(), String> {
        if self.rest.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "{} trailing bytes in serialized state",
                self.rest.len()
            ))
        }
    }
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
}
